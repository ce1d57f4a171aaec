// Missions, meshes, maps, plans, approvals, executions, telemetry, events and notes
// (docs/archive.md, schema version 3). Every Add* is one transaction; a non-empty request id that
// is already stored returns the stored row's id and writes nothing.
#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include "db/archive.hpp"
#include "db/blob_codec.hpp"

namespace terramesh::db {
namespace {

using internal::PointsBytes;
using internal::PointsFromBytes;
using internal::PoseBytes;
using internal::PoseFromBytes;
using internal::Prefixed;
using internal::ToBytes;

constexpr std::array<std::string_view, 7> kRequestTables = {
    "scans", "meshes", "maps", "plans", "approvals", "executions", "events"};

Status BindId(Statement& s, int index, int64_t id) {
  return id >= 0 ? s.BindInt64(index, id) : s.BindNull(index);
}
Status BindOptionalText(Statement& s, int index, const std::string& text) {
  return text.empty() ? s.BindNull(index) : s.BindText(index, text);
}
Status BindOptionalTime(Statement& s, int index, const std::optional<Time>& t) {
  return t ? s.BindInt64(index, ToUnixNanos(*t)) : s.BindNull(index);
}
Status BindOptionalPose(Statement& s, int index, const std::optional<Pose3>& T) {
  return T ? s.BindBlob(index, PoseBytes(*T)) : s.BindNull(index);
}
int64_t IdOrNone(const Statement& s, int column) {
  return s.ColumnIsNull(column) ? -1 : s.ColumnInt64(column);
}
std::optional<Time> OptionalTime(const Statement& s, int column) {
  if (s.ColumnIsNull(column)) return std::nullopt;
  return FromUnixNanos(s.ColumnInt64(column));
}

// Steps a statement that returns no row.
Status StepDone(Statement& s) {
  auto row = s.Step();
  if (!row.ok()) return row.error();
  return Status::Ok();
}

// Runs `read_row` for every row of `s`.
template <class F>
Status ForEachRow(Statement& s, F&& read_row) {
  for (;;) {
    auto row = s.Step();
    if (!row.ok()) return row.error();
    if (!*row) return Status::Ok();
    TM_RETURN_IF_ERROR(read_row(s));
  }
}

}  // namespace

std::string_view ToString(MissionStatus status) {
  switch (status) {
    case MissionStatus::kRunning:
      return "running";
    case MissionStatus::kGoalReached:
      return "goal_reached";
    case MissionStatus::kFailed:
      return "failed";
    case MissionStatus::kAborted:
      return "aborted";
  }
  return "running";
}

std::string_view ToString(MissionKind kind) {
  return kind == MissionKind::kImported ? "imported" : "traverse";
}

Result<MissionStatus> MissionStatusFromString(std::string_view text) {
  for (MissionStatus s : {MissionStatus::kRunning, MissionStatus::kGoalReached,
                          MissionStatus::kFailed, MissionStatus::kAborted}) {
    if (ToString(s) == text) return s;
  }
  return DataLoss("mission status '" + std::string(text) + "' is not one of running, " +
                  "goal_reached, failed, aborted");
}

std::string_view ToString(Decision decision) {
  return decision == Decision::kApproved ? "approved" : "rejected";
}

Result<int64_t> Archive::FindByRequestId(std::string_view table, std::string_view request_id) {
  TM_CHECK(std::find(kRequestTables.begin(), kRequestTables.end(), table) != kRequestTables.end())
      << "no request_id column in table " << table;
  if (request_id.empty()) return int64_t{-1};
  auto s = db_.Prepare("SELECT id FROM " + std::string(table) + " WHERE request_id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindText(1, request_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  return *row ? s->ColumnInt64(0) : int64_t{-1};
}

// ----------------------------------------------------------------------------------- missions

Result<int64_t> Archive::AddMission(const MissionRecord& m) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddMission"));
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto s = db_.Prepare(
      "INSERT INTO missions (name, mission_file, file_hash, server, started_unix_ns, "
      "ended_unix_ns, status, outcome, uid, kind) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindText(1, m.name));
  TM_RETURN_IF_ERROR(s->BindText(2, m.mission_file));
  TM_RETURN_IF_ERROR(s->BindText(3, m.file_hash));
  TM_RETURN_IF_ERROR(s->BindText(4, m.server));
  TM_RETURN_IF_ERROR(s->BindInt64(5, ToUnixNanos(m.started_at)));
  TM_RETURN_IF_ERROR(BindOptionalTime(*s, 6, m.ended_at));
  TM_RETURN_IF_ERROR(s->BindText(7, ToString(m.status)));
  TM_RETURN_IF_ERROR(s->BindText(8, m.outcome));
  TM_RETURN_IF_ERROR(s->BindText(9, m.uid));
  TM_RETURN_IF_ERROR(s->BindText(10, ToString(m.kind)));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  const int64_t id = db_.LastInsertRowId();
  auto g = db_.Prepare(
      "INSERT INTO mission_goals (mission_id, goal_index, x_m, y_m, tolerance_m, "
      "reached_unix_ns) VALUES (?, ?, ?, ?, ?, ?)");
  if (!g.ok()) return Prefixed(path(), g.error());
  for (const MissionGoal& goal : m.goals) {
    TM_RETURN_IF_ERROR(g->Reset());
    TM_RETURN_IF_ERROR(g->BindInt64(1, id));
    TM_RETURN_IF_ERROR(g->BindInt64(2, goal.index));
    TM_RETURN_IF_ERROR(g->BindDouble(3, goal.x_m));
    TM_RETURN_IF_ERROR(g->BindDouble(4, goal.y_m));
    TM_RETURN_IF_ERROR(g->BindDouble(5, goal.tolerance_m));
    TM_RETURN_IF_ERROR(BindOptionalTime(*g, 6, goal.reached_at));
    if (Status st = StepDone(*g); !st.ok()) return Prefixed(path(), st.error());
  }
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return id;
}

namespace {

constexpr std::string_view kSelectMission =
    "SELECT id, name, mission_file, file_hash, server, started_unix_ns, ended_unix_ns, status, "
    "outcome, uid, kind FROM missions";

Result<MissionRecord> RowToMission(const Statement& s) {
  MissionRecord m;
  m.id = s.ColumnInt64(0);
  m.name = s.ColumnText(1);
  m.mission_file = s.ColumnText(2);
  m.file_hash = s.ColumnText(3);
  m.server = s.ColumnText(4);
  m.started_at = FromUnixNanos(s.ColumnInt64(5));
  m.ended_at = OptionalTime(s, 6);
  auto status = MissionStatusFromString(s.ColumnText(7));
  if (!status.ok())
    return DataLoss("mission " + std::to_string(m.id) + ": " + status.error().message);
  m.status = *status;
  m.outcome = s.ColumnText(8);
  m.uid = s.ColumnText(9);
  m.kind = s.ColumnText(10) == "imported" ? MissionKind::kImported : MissionKind::kTraverse;
  return m;
}

}  // namespace

Result<MissionRecord> Archive::GetMission(int64_t mission_id) {
  auto s = db_.Prepare(std::string(kSelectMission) + " WHERE id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) return NotFound("archive " + path() + ": no mission " + std::to_string(mission_id));
  auto m = RowToMission(*s);
  if (!m.ok()) return Prefixed(path(), m.error());
  auto g = db_.Prepare(
      "SELECT goal_index, x_m, y_m, tolerance_m, reached_unix_ns FROM mission_goals "
      "WHERE mission_id = ? ORDER BY goal_index");
  if (!g.ok()) return Prefixed(path(), g.error());
  TM_RETURN_IF_ERROR(g->BindInt64(1, mission_id));
  Status read = ForEachRow(*g, [&](const Statement& r) -> Status {
    MissionGoal goal;
    goal.index = static_cast<int32_t>(r.ColumnInt64(0));
    goal.x_m = r.ColumnDouble(1);
    goal.y_m = r.ColumnDouble(2);
    goal.tolerance_m = r.ColumnDouble(3);
    goal.reached_at = OptionalTime(r, 4);
    m->goals.push_back(goal);
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return m;
}

Result<std::vector<MissionRecord>> Archive::ListMissions() {
  auto ids = db_.QueryTexts("SELECT id FROM missions ORDER BY id");
  if (!ids.ok()) return Prefixed(path(), ids.error());
  std::vector<MissionRecord> out;
  for (const std::string& id : *ids) {
    auto m = GetMission(std::stoll(id));
    if (!m.ok()) return m.error();
    out.push_back(std::move(*m));
  }
  return out;
}

Result<MissionRecord> Archive::FindRunningMission(std::string_view file_hash) {
  auto s = db_.Prepare(
      "SELECT id FROM missions WHERE file_hash = ? AND status = 'running' ORDER BY id DESC "
      "LIMIT 1");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindText(1, file_hash));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) {
    return NotFound("archive " + path() + ": no running mission of file hash " +
                    std::string(file_hash));
  }
  return GetMission(s->ColumnInt64(0));
}

Status Archive::MarkGoalReached(int64_t mission_id, int32_t goal_index, Time at) {
  TM_RETURN_IF_ERROR(WritableCurrent("MarkGoalReached"));
  auto s = db_.Prepare(
      "UPDATE mission_goals SET reached_unix_ns = ? WHERE mission_id = ? AND goal_index = ? AND "
      "reached_unix_ns IS NULL");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, ToUnixNanos(at)));
  TM_RETURN_IF_ERROR(s->BindInt64(2, mission_id));
  TM_RETURN_IF_ERROR(s->BindInt64(3, goal_index));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  return Status::Ok();
}

Status Archive::EndMission(int64_t mission_id, MissionStatus status, std::string_view outcome,
                           Time at) {
  TM_RETURN_IF_ERROR(WritableCurrent("EndMission"));
  auto s =
      db_.Prepare("UPDATE missions SET status = ?, outcome = ?, ended_unix_ns = ? WHERE id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindText(1, ToString(status)));
  TM_RETURN_IF_ERROR(s->BindText(2, outcome));
  if (status == MissionStatus::kRunning) {
    TM_RETURN_IF_ERROR(s->BindNull(3));
  } else {
    TM_RETURN_IF_ERROR(s->BindInt64(3, ToUnixNanos(at)));
  }
  TM_RETURN_IF_ERROR(s->BindInt64(4, mission_id));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  if (db_.Changes() == 0) {
    return NotFound("archive " + path() + ": no mission " + std::to_string(mission_id));
  }
  return Status::Ok();
}

// ------------------------------------------------------------------------------------- meshes

Result<int64_t> Archive::AddMesh(const MeshRecord& m) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddMesh"));
  if (Status v = m.mesh.Validate(); !v.ok()) {
    return InvalidArgument("archive " + path() +
                           ": refusing an invalid mesh: " + v.error().message);
  }
  if (m.frame != "map" && m.frame != "scanner") {
    return InvalidArgument("archive " + path() + ": mesh frame '" + m.frame +
                           "' is not 'map' or 'scanner'");
  }
  if (!m.mesh.face_source.empty() && m.mesh.face_source.size() != m.mesh.faces.size()) {
    return InvalidArgument("archive " + path() + ": mesh face_source has " +
                           std::to_string(m.mesh.face_source.size()) + " entries for " +
                           std::to_string(m.mesh.faces.size()) + " faces");
  }
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto existing = FindByRequestId("meshes", m.request_id);
  if (!existing.ok()) return existing.error();
  if (*existing >= 0) return *existing;
  auto s = db_.Prepare(
      "INSERT INTO meshes (mission_id, scan_id, rover_mesh_id, request_id, created_unix_ns, "
      "frame, t_map_mesh, vertices, faces, vertex_xyz_m, face_vertices, face_source, compute_s) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(BindId(*s, 1, m.mission_id));
  TM_RETURN_IF_ERROR(BindId(*s, 2, m.scan_id));
  TM_RETURN_IF_ERROR(BindId(*s, 3, m.rover_mesh_id));
  TM_RETURN_IF_ERROR(BindOptionalText(*s, 4, m.request_id));
  TM_RETURN_IF_ERROR(s->BindInt64(5, ToUnixNanos(m.created_at)));
  TM_RETURN_IF_ERROR(s->BindText(6, m.frame));
  TM_RETURN_IF_ERROR(s->BindBlob(7, PoseBytes(m.T_map_mesh)));
  TM_RETURN_IF_ERROR(s->BindInt64(8, static_cast<int64_t>(m.mesh.vertices.size())));
  TM_RETURN_IF_ERROR(s->BindInt64(9, static_cast<int64_t>(m.mesh.faces.size())));
  TM_RETURN_IF_ERROR(s->BindBlob(10, PointsBytes(m.mesh.vertices)));
  TM_RETURN_IF_ERROR(
      s->BindBlob(11, ToBytes(m.mesh.faces.empty() ? nullptr : m.mesh.faces.front().data(),
                              3 * m.mesh.faces.size())));
  if (m.mesh.face_source.empty()) {
    TM_RETURN_IF_ERROR(s->BindNull(12));
  } else {
    TM_RETURN_IF_ERROR(s->BindBlob(12, ToBytes(m.mesh.face_source.data(), m.mesh.faces.size())));
  }
  TM_RETURN_IF_ERROR(s->BindDouble(13, m.compute_s));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  const int64_t id = db_.LastInsertRowId();
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return id;
}

namespace {

constexpr std::string_view kSelectMeshInfo =
    "SELECT id, mission_id, scan_id, rover_mesh_id, request_id, created_unix_ns, frame, "
    "t_map_mesh, compute_s, vertices, faces FROM meshes";

Result<Archive::MeshInfo> RowToMeshInfo(const Statement& s) {
  Archive::MeshInfo info;
  MeshRecord& m = info.record;
  m.id = s.ColumnInt64(0);
  m.mission_id = IdOrNone(s, 1);
  m.scan_id = IdOrNone(s, 2);
  m.rover_mesh_id = IdOrNone(s, 3);
  m.request_id = s.ColumnText(4);
  m.created_at = FromUnixNanos(s.ColumnInt64(5));
  m.frame = s.ColumnText(6);
  auto T = PoseFromBytes(s.ColumnBlob(7), "mesh " + std::to_string(m.id) + " t_map_mesh");
  if (!T.ok()) return T.error();
  m.T_map_mesh = *T;
  m.compute_s = s.ColumnDouble(8);
  info.vertices = s.ColumnInt64(9);
  info.faces = s.ColumnInt64(10);
  return info;
}

}  // namespace

Result<std::vector<Archive::MeshInfo>> Archive::ListMeshes(int64_t mission_id) {
  auto s = db_.Prepare(std::string(kSelectMeshInfo) +
                       (mission_id >= 0 ? " WHERE mission_id = ? ORDER BY id" : " ORDER BY id"));
  if (!s.ok()) return Prefixed(path(), s.error());
  if (mission_id >= 0) TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  std::vector<MeshInfo> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    auto info = RowToMeshInfo(r);
    if (!info.ok()) return info.error();
    out.push_back(std::move(*info));
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

Result<MeshRecord> Archive::LoadMesh(int64_t mesh_id) {
  auto info_stmt = db_.Prepare(std::string(kSelectMeshInfo) + " WHERE id = ?");
  if (!info_stmt.ok()) return Prefixed(path(), info_stmt.error());
  TM_RETURN_IF_ERROR(info_stmt->BindInt64(1, mesh_id));
  auto row = info_stmt->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) return NotFound("archive " + path() + ": no mesh " + std::to_string(mesh_id));
  auto info = RowToMeshInfo(*info_stmt);
  if (!info.ok()) return Prefixed(path(), info.error());
  auto blobs =
      db_.Prepare("SELECT vertex_xyz_m, face_vertices, face_source FROM meshes WHERE id = ?");
  if (!blobs.ok()) return Prefixed(path(), blobs.error());
  TM_RETURN_IF_ERROR(blobs->BindInt64(1, mesh_id));
  auto brow = blobs->Step();
  if (!brow.ok()) return Prefixed(path(), brow.error());
  const std::string what = "archive " + path() + ": mesh " + std::to_string(mesh_id);
  MeshRecord m = std::move(info->record);
  auto vertices = PointsFromBytes(blobs->ColumnBlob(0), info->vertices, what + " vertex_xyz_m");
  if (!vertices.ok()) return vertices.error();
  m.mesh.vertices = std::move(*vertices);
  const auto faces = blobs->ColumnBlob(1);
  if (faces.size() != static_cast<size_t>(info->faces) * 3 * sizeof(int32_t)) {
    return DataLoss(what + ": face_vertices has " + std::to_string(faces.size()) + " bytes for " +
                    std::to_string(info->faces) + " faces");
  }
  m.mesh.faces.resize(static_cast<size_t>(info->faces));
  if (!faces.empty()) std::memcpy(m.mesh.faces.data(), faces.data(), faces.size());
  if (!blobs->ColumnIsNull(2)) {
    const auto source = blobs->ColumnBlob(2);
    if (source.size() != static_cast<size_t>(info->faces) * sizeof(int32_t)) {
      return DataLoss(what + ": face_source has " + std::to_string(source.size()) + " bytes");
    }
    m.mesh.face_source.resize(static_cast<size_t>(info->faces));
    if (!source.empty()) std::memcpy(m.mesh.face_source.data(), source.data(), source.size());
  }
  if (Status v = m.mesh.Validate(); !v.ok()) return DataLoss(what + ": " + v.error().message);
  return m;
}

// --------------------------------------------------------------------------------------- maps

Result<int64_t> Archive::AddMap(const MapRecord& m) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddMap"));
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto existing = FindByRequestId("maps", m.request_id);
  if (!existing.ok()) return existing.error();
  if (*existing >= 0) return *existing;
  auto s = db_.Prepare(
      "INSERT INTO maps (mission_id, rover_map_version, request_id, created_unix_ns) "
      "VALUES (?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(BindId(*s, 1, m.mission_id));
  TM_RETURN_IF_ERROR(BindId(*s, 2, m.rover_map_version));
  TM_RETURN_IF_ERROR(BindOptionalText(*s, 3, m.request_id));
  TM_RETURN_IF_ERROR(s->BindInt64(4, ToUnixNanos(m.created_at)));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  const int64_t id = db_.LastInsertRowId();
  auto e = db_.Prepare("INSERT INTO map_scans (map_id, scan_id, t_map_scanner) VALUES (?, ?, ?)");
  if (!e.ok()) return Prefixed(path(), e.error());
  for (const MapScan& entry : m.scans) {
    TM_RETURN_IF_ERROR(e->Reset());
    TM_RETURN_IF_ERROR(e->BindInt64(1, id));
    TM_RETURN_IF_ERROR(e->BindInt64(2, entry.scan_id));
    TM_RETURN_IF_ERROR(e->BindBlob(3, PoseBytes(entry.T_map_scanner)));
    if (Status st = StepDone(*e); !st.ok()) return Prefixed(path(), st.error());
  }
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return id;
}

Result<MapRecord> Archive::GetMap(int64_t map_id) {
  auto s = db_.Prepare(
      "SELECT id, mission_id, rover_map_version, request_id, created_unix_ns FROM maps "
      "WHERE id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, map_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) return NotFound("archive " + path() + ": no map " + std::to_string(map_id));
  MapRecord m;
  m.id = s->ColumnInt64(0);
  m.mission_id = IdOrNone(*s, 1);
  m.rover_map_version = IdOrNone(*s, 2);
  m.request_id = s->ColumnText(3);
  m.created_at = FromUnixNanos(s->ColumnInt64(4));
  auto e =
      db_.Prepare("SELECT scan_id, t_map_scanner FROM map_scans WHERE map_id = ? ORDER BY scan_id");
  if (!e.ok()) return Prefixed(path(), e.error());
  TM_RETURN_IF_ERROR(e->BindInt64(1, map_id));
  Status read = ForEachRow(*e, [&](const Statement& r) -> Status {
    MapScan entry;
    entry.scan_id = r.ColumnInt64(0);
    auto T = PoseFromBytes(r.ColumnBlob(1), "map " + std::to_string(map_id) + " scan " +
                                                std::to_string(entry.scan_id));
    if (!T.ok()) return T.error();
    entry.T_map_scanner = *T;
    m.scans.push_back(entry);
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return m;
}

Result<MapRecord> Archive::LatestMap(int64_t mission_id) {
  auto s = db_.Prepare("SELECT id FROM maps WHERE mission_id = ? ORDER BY id DESC LIMIT 1");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) {
    return NotFound("archive " + path() + ": mission " + std::to_string(mission_id) +
                    " has no map");
  }
  return GetMap(s->ColumnInt64(0));
}

// -------------------------------------------------------------------------------------- plans

Result<int64_t> Archive::AddPlan(const PlanRecord& p) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddPlan"));
  for (size_t i = 0; i < p.segments.size(); ++i) {
    const PlanSegment& seg = p.segments[i];
    if (seg.index != static_cast<int32_t>(i)) {
      return InvalidArgument("archive " + path() + ": plan segment " + std::to_string(i) +
                             " has index " + std::to_string(seg.index));
    }
    for (const auto& w : seg.waypoints_map) {
      if (!w.allFinite()) {
        return InvalidArgument("archive " + path() + ": plan segment " + std::to_string(i) +
                               " has a non-finite waypoint");
      }
    }
  }
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto existing = FindByRequestId("plans", p.request_id);
  if (!existing.ok()) return existing.error();
  if (*existing >= 0) return *existing;
  auto s = db_.Prepare(
      "INSERT INTO plans (mission_id, rover_plan_id, request_id, created_unix_ns, cost_function, "
      "start_x_m, start_y_m, start_z_m, goal_x_m, goal_y_m, goal_z_m, length_m, cost, "
      "map_version) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(BindId(*s, 1, p.mission_id));
  TM_RETURN_IF_ERROR(BindId(*s, 2, p.rover_plan_id));
  TM_RETURN_IF_ERROR(BindOptionalText(*s, 3, p.request_id));
  TM_RETURN_IF_ERROR(s->BindInt64(4, ToUnixNanos(p.created_at)));
  TM_RETURN_IF_ERROR(s->BindText(5, p.cost_function));
  for (int k = 0; k < 3; ++k) {
    TM_RETURN_IF_ERROR(s->BindDouble(6 + k, p.start_map[k]));
    TM_RETURN_IF_ERROR(s->BindDouble(9 + k, p.goal_map[k]));
  }
  TM_RETURN_IF_ERROR(s->BindDouble(12, p.length_m));
  TM_RETURN_IF_ERROR(s->BindDouble(13, p.cost));
  TM_RETURN_IF_ERROR(BindId(*s, 14, p.map_version));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  const int64_t id = db_.LastInsertRowId();
  auto c = db_.Prepare("INSERT INTO plan_cost_parameters (plan_id, name, value) VALUES (?, ?, ?)");
  if (!c.ok()) return Prefixed(path(), c.error());
  for (const CostParameter& param : p.cost_parameters) {
    TM_RETURN_IF_ERROR(c->Reset());
    TM_RETURN_IF_ERROR(c->BindInt64(1, id));
    TM_RETURN_IF_ERROR(c->BindText(2, param.name));
    TM_RETURN_IF_ERROR(c->BindDouble(3, param.value));
    if (Status st = StepDone(*c); !st.ok()) return Prefixed(path(), st.error());
  }
  auto g = db_.Prepare(
      "INSERT INTO plan_segments (plan_id, segment_index, waypoints, waypoints_m, length_m, "
      "max_slope_rad, cost, segment_hash) VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  if (!g.ok()) return Prefixed(path(), g.error());
  for (const PlanSegment& seg : p.segments) {
    TM_RETURN_IF_ERROR(g->Reset());
    TM_RETURN_IF_ERROR(g->BindInt64(1, id));
    TM_RETURN_IF_ERROR(g->BindInt64(2, seg.index));
    TM_RETURN_IF_ERROR(g->BindInt64(3, static_cast<int64_t>(seg.waypoints_map.size())));
    TM_RETURN_IF_ERROR(g->BindBlob(4, PointsBytes(seg.waypoints_map)));
    TM_RETURN_IF_ERROR(g->BindDouble(5, seg.length_m));
    TM_RETURN_IF_ERROR(g->BindDouble(6, seg.max_slope_rad));
    TM_RETURN_IF_ERROR(g->BindDouble(7, seg.cost));
    TM_RETURN_IF_ERROR(g->BindText(8, seg.segment_hash));
    if (Status st = StepDone(*g); !st.ok()) return Prefixed(path(), st.error());
  }
  if (Status done = tx->Commit(); !done.ok()) return Prefixed(path(), done.error());
  return id;
}

Result<PlanRecord> Archive::GetPlan(int64_t plan_id) {
  auto s = db_.Prepare(
      "SELECT id, mission_id, rover_plan_id, request_id, created_unix_ns, cost_function, "
      "start_x_m, start_y_m, start_z_m, goal_x_m, goal_y_m, goal_z_m, length_m, cost, "
      "map_version FROM plans WHERE id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, plan_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) return NotFound("archive " + path() + ": no plan " + std::to_string(plan_id));
  PlanRecord p;
  p.id = s->ColumnInt64(0);
  p.mission_id = IdOrNone(*s, 1);
  p.rover_plan_id = IdOrNone(*s, 2);
  p.request_id = s->ColumnText(3);
  p.created_at = FromUnixNanos(s->ColumnInt64(4));
  p.cost_function = s->ColumnText(5);
  for (int k = 0; k < 3; ++k) {
    p.start_map[k] = s->ColumnDouble(6 + k);
    p.goal_map[k] = s->ColumnDouble(9 + k);
  }
  p.length_m = s->ColumnDouble(12);
  p.cost = s->ColumnDouble(13);
  p.map_version = IdOrNone(*s, 14);
  auto c =
      db_.Prepare("SELECT name, value FROM plan_cost_parameters WHERE plan_id = ? ORDER BY rowid");
  if (!c.ok()) return Prefixed(path(), c.error());
  TM_RETURN_IF_ERROR(c->BindInt64(1, plan_id));
  Status read_c = ForEachRow(*c, [&](const Statement& r) -> Status {
    p.cost_parameters.push_back({r.ColumnText(0), r.ColumnDouble(1)});
    return Status::Ok();
  });
  if (!read_c.ok()) return Prefixed(path(), read_c.error());
  auto g = db_.Prepare(
      "SELECT segment_index, waypoints, waypoints_m, length_m, max_slope_rad, cost, segment_hash "
      "FROM plan_segments WHERE plan_id = ? ORDER BY segment_index");
  if (!g.ok()) return Prefixed(path(), g.error());
  TM_RETURN_IF_ERROR(g->BindInt64(1, plan_id));
  Status read_g = ForEachRow(*g, [&](const Statement& r) -> Status {
    PlanSegment seg;
    seg.index = static_cast<int32_t>(r.ColumnInt64(0));
    auto w = PointsFromBytes(r.ColumnBlob(2), r.ColumnInt64(1),
                             "plan " + std::to_string(plan_id) + " segment " +
                                 std::to_string(seg.index) + " waypoints_m");
    if (!w.ok()) return w.error();
    seg.waypoints_map = std::move(*w);
    seg.length_m = r.ColumnDouble(3);
    seg.max_slope_rad = r.ColumnDouble(4);
    seg.cost = r.ColumnDouble(5);
    seg.segment_hash = r.ColumnText(6);
    p.segments.push_back(std::move(seg));
    return Status::Ok();
  });
  if (!read_g.ok()) return Prefixed(path(), read_g.error());
  return p;
}

Result<std::vector<PlanRecord>> Archive::ListPlans(int64_t mission_id) {
  auto ids = db_.Prepare(mission_id >= 0 ? "SELECT id FROM plans WHERE mission_id = ? ORDER BY id"
                                         : "SELECT id FROM plans ORDER BY id");
  if (!ids.ok()) return Prefixed(path(), ids.error());
  if (mission_id >= 0) TM_RETURN_IF_ERROR(ids->BindInt64(1, mission_id));
  std::vector<int64_t> found;
  Status read = ForEachRow(*ids, [&](const Statement& r) -> Status {
    found.push_back(r.ColumnInt64(0));
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  std::vector<PlanRecord> out;
  for (int64_t id : found) {
    auto p = GetPlan(id);
    if (!p.ok()) return p.error();
    out.push_back(std::move(*p));
  }
  return out;
}

// ------------------------------------------------------------------ approvals and executions

Result<int64_t> Archive::AddApproval(const ApprovalRecord& a) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddApproval"));
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto existing = FindByRequestId("approvals", a.request_id);
  if (!existing.ok()) return existing.error();
  if (*existing >= 0) return *existing;
  auto s = db_.Prepare(
      "INSERT INTO approvals (plan_id, segment_index, decision, operator, policy, "
      "decided_unix_ns, segment_hash, reason, request_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, a.plan_id));
  TM_RETURN_IF_ERROR(s->BindInt64(2, a.segment_index));
  TM_RETURN_IF_ERROR(s->BindText(3, ToString(a.decision)));
  TM_RETURN_IF_ERROR(s->BindText(4, a.operator_name));
  TM_RETURN_IF_ERROR(s->BindText(5, a.policy));
  TM_RETURN_IF_ERROR(s->BindInt64(6, ToUnixNanos(a.decided_at)));
  TM_RETURN_IF_ERROR(s->BindText(7, a.segment_hash));
  TM_RETURN_IF_ERROR(s->BindText(8, a.reason));
  TM_RETURN_IF_ERROR(BindOptionalText(*s, 9, a.request_id));
  if (Status st = StepDone(*s); !st.ok()) {
    return Prefixed(
        path(), {st.error().code, "approval of plan " + std::to_string(a.plan_id) + " segment " +
                                      std::to_string(a.segment_index) + ": " + st.error().message});
  }
  const int64_t id = db_.LastInsertRowId();
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return id;
}

Result<std::vector<ApprovalRecord>> Archive::ListApprovals(int64_t plan_id) {
  auto s = db_.Prepare(
      "SELECT id, plan_id, segment_index, decision, operator, policy, decided_unix_ns, "
      "segment_hash, reason, request_id FROM approvals WHERE plan_id = ? ORDER BY id");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, plan_id));
  std::vector<ApprovalRecord> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    ApprovalRecord a;
    a.id = r.ColumnInt64(0);
    a.plan_id = r.ColumnInt64(1);
    a.segment_index = static_cast<int32_t>(r.ColumnInt64(2));
    a.decision = r.ColumnText(3) == "approved" ? Decision::kApproved : Decision::kRejected;
    a.operator_name = r.ColumnText(4);
    a.policy = r.ColumnText(5);
    a.decided_at = FromUnixNanos(r.ColumnInt64(6));
    a.segment_hash = r.ColumnText(7);
    a.reason = r.ColumnText(8);
    a.request_id = r.ColumnText(9);
    out.push_back(std::move(a));
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

Result<int64_t> Archive::AddExecution(const ExecutionRecord& e) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddExecution"));
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto existing = FindByRequestId("executions", e.request_id);
  if (!existing.ok()) return existing.error();
  if (*existing >= 0) return *existing;
  auto s = db_.Prepare(
      "INSERT INTO executions (plan_id, segment_index, request_id, started_unix_ns, "
      "ended_unix_ns, outcome, distance_m, t_map_base_estimated_end, t_map_base_true_end, "
      "message) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, e.plan_id));
  TM_RETURN_IF_ERROR(s->BindInt64(2, e.segment_index));
  TM_RETURN_IF_ERROR(BindOptionalText(*s, 3, e.request_id));
  TM_RETURN_IF_ERROR(s->BindInt64(4, ToUnixNanos(e.started_at)));
  TM_RETURN_IF_ERROR(BindOptionalTime(*s, 5, e.ended_at));
  TM_RETURN_IF_ERROR(s->BindText(6, e.outcome));
  TM_RETURN_IF_ERROR(s->BindDouble(7, e.distance_m));
  TM_RETURN_IF_ERROR(BindOptionalPose(*s, 8, e.T_map_base_estimated_end));
  TM_RETURN_IF_ERROR(BindOptionalPose(*s, 9, e.T_map_base_true_end));
  TM_RETURN_IF_ERROR(s->BindText(10, e.message));
  if (Status st = StepDone(*s); !st.ok()) {
    return Prefixed(
        path(), {st.error().code, "execution of plan " + std::to_string(e.plan_id) + " segment " +
                                      std::to_string(e.segment_index) + ": " + st.error().message});
  }
  const int64_t id = db_.LastInsertRowId();
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return id;
}

Status Archive::FinishExecution(const ExecutionRecord& e) {
  TM_RETURN_IF_ERROR(WritableCurrent("FinishExecution"));
  auto s = db_.Prepare(
      "UPDATE executions SET ended_unix_ns = ?, outcome = ?, distance_m = ?, "
      "t_map_base_estimated_end = ?, t_map_base_true_end = ?, message = ? WHERE id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(BindOptionalTime(*s, 1, e.ended_at));
  TM_RETURN_IF_ERROR(s->BindText(2, e.outcome));
  TM_RETURN_IF_ERROR(s->BindDouble(3, e.distance_m));
  TM_RETURN_IF_ERROR(BindOptionalPose(*s, 4, e.T_map_base_estimated_end));
  TM_RETURN_IF_ERROR(BindOptionalPose(*s, 5, e.T_map_base_true_end));
  TM_RETURN_IF_ERROR(s->BindText(6, e.message));
  TM_RETURN_IF_ERROR(s->BindInt64(7, e.id));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  if (db_.Changes() == 0) {
    return NotFound("archive " + path() + ": no execution " + std::to_string(e.id));
  }
  return Status::Ok();
}

Result<std::vector<ExecutionRecord>> Archive::ListExecutions(int64_t mission_id) {
  auto s = db_.Prepare(
      "SELECT e.id, e.plan_id, e.segment_index, e.request_id, e.started_unix_ns, "
      "e.ended_unix_ns, e.outcome, e.distance_m, e.t_map_base_estimated_end, "
      "e.t_map_base_true_end, e.message FROM executions e JOIN plans p ON p.id = e.plan_id "
      "WHERE p.mission_id = ? ORDER BY e.id");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  std::vector<ExecutionRecord> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    ExecutionRecord e;
    e.id = r.ColumnInt64(0);
    e.plan_id = r.ColumnInt64(1);
    e.segment_index = static_cast<int32_t>(r.ColumnInt64(2));
    e.request_id = r.ColumnText(3);
    e.started_at = FromUnixNanos(r.ColumnInt64(4));
    e.ended_at = OptionalTime(r, 5);
    e.outcome = r.ColumnText(6);
    e.distance_m = r.ColumnDouble(7);
    const std::string what = "execution " + std::to_string(e.id);
    if (!r.ColumnIsNull(8)) {
      auto T = PoseFromBytes(r.ColumnBlob(8), what + " t_map_base_estimated_end");
      if (!T.ok()) return T.error();
      e.T_map_base_estimated_end = *T;
    }
    if (!r.ColumnIsNull(9)) {
      auto T = PoseFromBytes(r.ColumnBlob(9), what + " t_map_base_true_end");
      if (!T.ok()) return T.error();
      e.T_map_base_true_end = *T;
    }
    e.message = r.ColumnText(10);
    out.push_back(std::move(e));
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

// ---------------------------------------------------------------------------------- telemetry

Result<TelemetryInsert> Archive::AddTelemetry(int64_t mission_id,
                                              const std::vector<TelemetrySample>& samples) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddTelemetry"));
  TelemetryInsert out;
  if (samples.empty()) return out;
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  // OR IGNORE skips only the UNIQUE (mission_id, stamp) conflict's row; a foreign-key or CHECK
  // failure still fails the batch (IGNORE does not apply to foreign keys).
  auto s = db_.Prepare(
      "INSERT OR IGNORE INTO telemetry (mission_id, stamp_unix_ns, state, x_m, y_m, z_m, "
      "roll_rad, pitch_rad, yaw_rad, true_x_m, true_y_m, true_z_m, true_roll_rad, "
      "true_pitch_rad, true_yaw_rad, speed_mps, yaw_rate_radps, cross_track_error_m, "
      "heading_error_rad, position_sigma_m, rover_session) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  for (const TelemetrySample& t : samples) {
    TM_RETURN_IF_ERROR(s->Reset());
    TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
    TM_RETURN_IF_ERROR(s->BindInt64(2, ToUnixNanos(t.stamp)));
    TM_RETURN_IF_ERROR(s->BindText(3, t.state));
    const Eigen::Vector3d p = t.T_map_base_estimated.translation();
    const Eigen::Vector3d rpy = RollPitchYawFromRotation(t.T_map_base_estimated.rotation());
    for (int k = 0; k < 3; ++k) {
      TM_RETURN_IF_ERROR(s->BindDouble(4 + k, p[k]));
      TM_RETURN_IF_ERROR(s->BindDouble(7 + k, rpy[k]));
    }
    if (t.T_map_base_true) {
      const Eigen::Vector3d pt = t.T_map_base_true->translation();
      const Eigen::Vector3d rt = RollPitchYawFromRotation(t.T_map_base_true->rotation());
      for (int k = 0; k < 3; ++k) {
        TM_RETURN_IF_ERROR(s->BindDouble(10 + k, pt[k]));
        TM_RETURN_IF_ERROR(s->BindDouble(13 + k, rt[k]));
      }
    } else {
      for (int k = 10; k < 16; ++k) TM_RETURN_IF_ERROR(s->BindNull(k));
    }
    TM_RETURN_IF_ERROR(s->BindDouble(16, t.speed_mps));
    TM_RETURN_IF_ERROR(s->BindDouble(17, t.yaw_rate_radps));
    TM_RETURN_IF_ERROR(s->BindDouble(18, t.cross_track_error_m));
    TM_RETURN_IF_ERROR(s->BindDouble(19, t.heading_error_rad));
    TM_RETURN_IF_ERROR(s->BindDouble(20, t.position_sigma_m));
    TM_RETURN_IF_ERROR(s->BindInt64(21, t.rover_session));
    if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
    if (db_.Changes() == 1) {
      ++out.inserted;
    } else {
      ++out.duplicates;
    }
  }
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return out;
}

Result<std::vector<TelemetrySample>> Archive::TelemetryBetween(int64_t mission_id, Time from,
                                                               Time to) {
  auto s = db_.Prepare(
      "SELECT stamp_unix_ns, state, x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad, true_x_m, "
      "true_y_m, true_z_m, true_roll_rad, true_pitch_rad, true_yaw_rad, speed_mps, "
      "yaw_rate_radps, cross_track_error_m, heading_error_rad, position_sigma_m, rover_session "
      "FROM telemetry WHERE mission_id = ? AND stamp_unix_ns BETWEEN ? AND ? "
      "ORDER BY rover_session, stamp_unix_ns");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  TM_RETURN_IF_ERROR(s->BindInt64(2, ToUnixNanos(from)));
  TM_RETURN_IF_ERROR(s->BindInt64(3, ToUnixNanos(to)));
  std::vector<TelemetrySample> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    TelemetrySample t;
    t.stamp = FromUnixNanos(r.ColumnInt64(0));
    t.state = r.ColumnText(1);
    t.T_map_base_estimated = MakePose(r.ColumnDouble(2), r.ColumnDouble(3), r.ColumnDouble(4),
                                      r.ColumnDouble(5), r.ColumnDouble(6), r.ColumnDouble(7));
    if (!r.ColumnIsNull(8)) {
      t.T_map_base_true = MakePose(r.ColumnDouble(8), r.ColumnDouble(9), r.ColumnDouble(10),
                                   r.ColumnDouble(11), r.ColumnDouble(12), r.ColumnDouble(13));
    }
    t.speed_mps = r.ColumnDouble(14);
    t.yaw_rate_radps = r.ColumnDouble(15);
    t.cross_track_error_m = r.ColumnDouble(16);
    t.heading_error_rad = r.ColumnDouble(17);
    t.position_sigma_m = r.ColumnDouble(18);
    t.rover_session = static_cast<int32_t>(r.ColumnInt64(19));
    out.push_back(std::move(t));
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

Result<int64_t> Archive::TelemetryCount(int64_t mission_id) {
  auto n = db_.QueryInt("SELECT COUNT(*) FROM telemetry WHERE mission_id = " +
                        std::to_string(mission_id));
  if (!n.ok()) return Prefixed(path(), n.error());
  return n;
}

// ---------------------------------------------------------------------------- events, notes

Result<int64_t> Archive::AddEvent(const EventRecord& e) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddEvent"));
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  auto existing = FindByRequestId("events", e.request_id);
  if (!existing.ok()) return existing.error();
  if (*existing >= 0) return *existing;
  auto s = db_.Prepare(
      "INSERT INTO events (mission_id, stamp_unix_ns, kind, message, request_id) "
      "VALUES (?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(BindId(*s, 1, e.mission_id));
  TM_RETURN_IF_ERROR(s->BindInt64(2, ToUnixNanos(e.stamp)));
  TM_RETURN_IF_ERROR(s->BindText(3, e.kind));
  TM_RETURN_IF_ERROR(s->BindText(4, e.message));
  TM_RETURN_IF_ERROR(BindOptionalText(*s, 5, e.request_id));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  const int64_t id = db_.LastInsertRowId();
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return id;
}

Result<int64_t> Archive::AddEvents(const std::vector<EventRecord>& events) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddEvents"));
  if (events.empty()) return int64_t{0};
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  // OR IGNORE: a request id already stored is skipped (the only UNIQUE constraint of events).
  auto s = db_.Prepare(
      "INSERT OR IGNORE INTO events (mission_id, stamp_unix_ns, kind, message, request_id) "
      "VALUES (?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  int64_t inserted = 0;
  for (const EventRecord& e : events) {
    TM_RETURN_IF_ERROR(s->Reset());
    TM_RETURN_IF_ERROR(BindId(*s, 1, e.mission_id));
    TM_RETURN_IF_ERROR(s->BindInt64(2, ToUnixNanos(e.stamp)));
    TM_RETURN_IF_ERROR(s->BindText(3, e.kind));
    TM_RETURN_IF_ERROR(s->BindText(4, e.message));
    TM_RETURN_IF_ERROR(BindOptionalText(*s, 5, e.request_id));
    if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
    inserted += db_.Changes();
  }
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return inserted;
}

Result<std::vector<EventRecord>> Archive::ListEvents(int64_t mission_id) {
  auto s = db_.Prepare(
      "SELECT id, mission_id, stamp_unix_ns, kind, message, request_id FROM events "
      "WHERE mission_id = ? ORDER BY id");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  std::vector<EventRecord> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    out.push_back({r.ColumnInt64(0), IdOrNone(r, 1), FromUnixNanos(r.ColumnInt64(2)),
                   r.ColumnText(3), r.ColumnText(4), r.ColumnText(5)});
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

Result<int64_t> Archive::AddAudit(const std::vector<AuditRecord>& records) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddAudit"));
  if (records.empty()) return int64_t{0};
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  // OR IGNORE: a record copied before (same origin, sequence and time) is skipped.
  auto s = db_.Prepare(
      "INSERT OR IGNORE INTO audit (mission_id, origin, rover_sequence, rover_stamp_ns, unix_ns, "
      "principal, role, auth_method, peer, method, request_id, request_sha256, code, message) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  int64_t inserted = 0;
  for (const AuditRecord& a : records) {
    TM_RETURN_IF_ERROR(s->Reset());
    TM_RETURN_IF_ERROR(BindId(*s, 1, a.mission_id));
    TM_RETURN_IF_ERROR(s->BindText(2, a.origin));
    TM_RETURN_IF_ERROR(s->BindInt64(3, a.rover_sequence));
    TM_RETURN_IF_ERROR(s->BindInt64(4, ToUnixNanos(a.rover_stamp)));
    TM_RETURN_IF_ERROR(s->BindInt64(5, a.unix_ns));
    int column = 6;
    for (const std::string* text : {&a.principal, &a.role, &a.auth_method, &a.peer, &a.method,
                                    &a.request_id, &a.request_sha256, &a.code, &a.message}) {
      TM_RETURN_IF_ERROR(s->BindText(column++, *text));
    }
    if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
    inserted += db_.Changes();
  }
  if (Status c = tx->Commit(); !c.ok()) return Prefixed(path(), c.error());
  return inserted;
}

Result<std::vector<AuditRecord>> Archive::ListAudit(int64_t mission_id) {
  auto s = db_.Prepare(
      "SELECT id, mission_id, origin, rover_sequence, rover_stamp_ns, unix_ns, principal, role, "
      "auth_method, peer, method, request_id, request_sha256, code, message FROM audit "
      "WHERE ? < 0 OR mission_id = ? ORDER BY origin, unix_ns, rover_sequence");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  TM_RETURN_IF_ERROR(s->BindInt64(2, mission_id));
  std::vector<AuditRecord> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    AuditRecord a;
    a.id = r.ColumnInt64(0);
    a.mission_id = IdOrNone(r, 1);
    a.origin = r.ColumnText(2);
    a.rover_sequence = r.ColumnInt64(3);
    a.rover_stamp = FromUnixNanos(r.ColumnInt64(4));
    a.unix_ns = r.ColumnInt64(5);
    int column = 6;
    for (std::string* text : {&a.principal, &a.role, &a.auth_method, &a.peer, &a.method,
                              &a.request_id, &a.request_sha256, &a.code, &a.message}) {
      *text = r.ColumnText(column++);
    }
    out.push_back(std::move(a));
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

Result<int64_t> Archive::AddNote(const NoteRecord& n) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddNote"));
  if (n.text.empty()) return InvalidArgument("archive " + path() + ": a note needs a text");
  auto s = db_.Prepare(
      "INSERT INTO notes (mission_id, stamp_unix_ns, author, text) VALUES (?, ?, ?, ?)");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(BindId(*s, 1, n.mission_id));
  TM_RETURN_IF_ERROR(s->BindInt64(2, ToUnixNanos(n.stamp)));
  TM_RETURN_IF_ERROR(s->BindText(3, n.author));
  TM_RETURN_IF_ERROR(s->BindText(4, n.text));
  if (Status st = StepDone(*s); !st.ok()) return Prefixed(path(), st.error());
  return db_.LastInsertRowId();
}

Result<std::vector<NoteRecord>> Archive::ListNotes(int64_t mission_id) {
  auto s = db_.Prepare(
      mission_id >= 0
          ? "SELECT id, mission_id, stamp_unix_ns, author, text FROM notes WHERE mission_id = ? "
            "ORDER BY id"
          : "SELECT id, mission_id, stamp_unix_ns, author, text FROM notes ORDER BY id");
  if (!s.ok()) return Prefixed(path(), s.error());
  if (mission_id >= 0) TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  std::vector<NoteRecord> out;
  Status read = ForEachRow(*s, [&](const Statement& r) -> Status {
    out.push_back({r.ColumnInt64(0), IdOrNone(r, 1), FromUnixNanos(r.ColumnInt64(2)),
                   r.ColumnText(3), r.ColumnText(4)});
    return Status::Ok();
  });
  if (!read.ok()) return Prefixed(path(), read.error());
  return out;
}

// ------------------------------------------------------------------------ planned vs driven

Result<TraversePath> Archive::PlannedVersusDriven(int64_t mission_id) {
  TraversePath out;
  auto executions = ListExecutions(mission_id);
  if (!executions.ok()) return executions.error();
  std::vector<int64_t> plan_ids;
  std::vector<PlanRecord> plans;
  for (const ExecutionRecord& e : *executions) {
    auto it = std::find(plan_ids.begin(), plan_ids.end(), e.plan_id);
    size_t k = static_cast<size_t>(it - plan_ids.begin());
    if (it == plan_ids.end()) {
      auto p = GetPlan(e.plan_id);
      if (!p.ok()) return p.error();
      plan_ids.push_back(e.plan_id);
      plans.push_back(std::move(*p));
      k = plans.size() - 1;
    }
    const auto& segments = plans[k].segments;
    TM_CHECK(e.segment_index >= 0 && static_cast<size_t>(e.segment_index) < segments.size())
        << "foreign key of executions lets segment " << e.segment_index << " through";
    out.segments.push_back({e.plan_id, segments[static_cast<size_t>(e.segment_index)], e});
  }
  auto telemetry = TelemetryBetween(mission_id, FromUnixNanos(std::numeric_limits<int64_t>::min()),
                                    FromUnixNanos(std::numeric_limits<int64_t>::max()));
  if (!telemetry.ok()) return telemetry.error();
  for (const TelemetrySample& t : *telemetry) {
    out.driven_estimated.push_back(t.T_map_base_estimated.translation());
    if (t.T_map_base_true) out.driven_true.push_back(t.T_map_base_true->translation());
  }
  auto scans = ListScans(mission_id);
  if (!scans.ok()) return scans.error();
  for (const ArchivedScan& s : *scans) {
    out.scan_positions.push_back(s.stats.T_map_scanner_estimated.translation());
  }
  return out;
}

}  // namespace terramesh::db
