// `ground_app archive ...`: the ground archive (docs/archive.md, docs/operator-guide.md).
//   archive ls     --archive FILE.db [--json]
//   archive show   --archive FILE.db (mission|scan|mesh|plan|map) ID [--json]
//   archive show   --archive FILE.db audit [MISSION] [--json]
//   archive export --archive FILE.db scan ID --out FILE.ply
//   archive export --archive FILE.db mesh ID --out FILE.ply [--map-frame]
//   archive export --archive FILE.db telemetry MISSION --out FILE.csv [--from NS] [--to NS]
//   archive export --archive FILE.db path MISSION --out FILE.csv
//   archive note   --archive FILE.db [--mission ID] --author NAME TEXT
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>

#include "common/core/text.hpp"
#include "common/estimation/robot_log_streams.hpp"
#include "db/archive.hpp"
#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/json_util.hpp"
#include "ground_app/model/archive_export.hpp"
#include "ground_app/model/archive_view.hpp"

namespace terramesh::ground {
namespace {

using nlohmann::json;

// Free text from the archive, safe to print to a terminal (no escape sequences pass through).
std::string Esc(const std::string& text) { return EscapeControl(text); }

// "2026-12-24T19:42:42.123Z"
std::string UtcTime(int64_t unix_ns) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ns / 1000000000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[128];  // room for any int in every field, as -Wformat-truncation reckons
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>((unix_ns / 1000000) % 1000));
  return buffer;
}

json OptionalNs(const std::optional<Time>& t) { return t ? json(ToUnixNanos(*t)) : json(nullptr); }

json ScanJson(const db::ArchivedScan& s) {
  json j = StatsJson(s.stats);
  j["archive_id"] = s.archive_id;
  j["origin"] = s.origin.origin;
  j["rover_scan_id"] = s.origin.rover_scan_id >= 0 ? json(s.origin.rover_scan_id) : nullptr;
  j["mission_id"] = s.origin.mission_id >= 0 ? json(s.origin.mission_id) : nullptr;
  j["archived_unix_ns"] = ToUnixNanos(s.archived_at);
  return j;
}

json MissionJson(const MissionSummary& s) {
  const db::MissionRecord& m = s.mission;
  json goals = json::array();
  for (const auto& g : m.goals) {
    goals.push_back({{"index", g.index},
                     {"x_m", g.x_m},
                     {"y_m", g.y_m},
                     {"tolerance_m", g.tolerance_m},
                     {"reached_unix_ns", OptionalNs(g.reached_at)}});
  }
  return {{"mission_id", m.id},
          {"name", m.name},
          {"server", m.server},
          {"status", std::string(db::ToString(m.status))},
          {"kind", std::string(db::ToString(m.kind))},
          {"outcome", m.outcome},
          {"started_unix_ns", ToUnixNanos(m.started_at)},
          {"ended_unix_ns", OptionalNs(m.ended_at)},
          {"goals", std::move(goals)},
          {"scans", s.scans},
          {"meshes", s.meshes},
          {"plans", s.plans},
          {"segments_driven", s.segments_driven},
          {"distance_driven_m", s.distance_driven_m},
          {"telemetry", s.telemetry},
          {"events", s.events},
          {"notes", s.notes}};
}

json PlanJson(const db::PlanRecord& p) {
  json params = json::object();
  for (const auto& c : p.cost_parameters) params[c.name] = c.value;
  json segments = json::array();
  for (const auto& s : p.segments) {
    json waypoints = json::array();
    for (const auto& w : s.waypoints_map) waypoints.push_back({w.x(), w.y(), w.z()});
    segments.push_back({{"index", s.index},
                        {"length_m", s.length_m},
                        {"max_slope_deg", RadToDeg(s.max_slope_rad)},
                        {"cost", s.cost},
                        {"segment_hash", s.segment_hash},
                        {"waypoints_m", std::move(waypoints)}});
  }
  return {{"plan_id", p.id},
          {"mission_id", p.mission_id >= 0 ? json(p.mission_id) : nullptr},
          {"rover_plan_id", p.rover_plan_id >= 0 ? json(p.rover_plan_id) : nullptr},
          {"created_unix_ns", ToUnixNanos(p.created_at)},
          {"cost_function", p.cost_function},
          {"cost_parameters", std::move(params)},
          {"start_m", {p.start_map.x(), p.start_map.y(), p.start_map.z()}},
          {"goal_m", {p.goal_map.x(), p.goal_map.y(), p.goal_map.z()}},
          {"length_m", p.length_m},
          {"cost", p.cost},
          {"map_version", p.map_version},
          {"segments", std::move(segments)}};
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

struct ArchiveLsOptions {
  std::string archive;
  bool json = false;
};

void RunArchiveLs(const ArchiveLsOptions& o, CommandContext& ctx) {
  auto listing = ListArchive(o.archive);
  if (!listing.ok()) {
    // Whatever is wrong with the file given (missing, foreign, damaged) is bad input.
    ctx.Fail(o.json, ExitCode::kBadInput, listing.error());
    return;
  }
  if (o.json) {
    json scans = json::array();
    for (const auto& s : listing->scans) scans.push_back(ScanJson(s));
    json missions = json::array();
    for (const auto& m : listing->missions) missions.push_back(MissionJson(m));
    ctx.EmitJson({{"archive", listing->path},
                  {"schema_version", listing->schema_version},
                  {"scan_count", listing->scans.size()},
                  {"total_points", listing->total_points},
                  {"mission_count", listing->missions.size()},
                  {"meshes", listing->meshes},
                  {"plans", listing->plans},
                  {"telemetry", listing->telemetry},
                  {"events", listing->events},
                  {"notes", listing->notes},
                  {"missions", std::move(missions)},
                  {"scans", std::move(scans)}});
    return;
  }
  std::ostream& out = *ctx.out;
  out << listing->path << ": " << listing->missions.size() << " missions, " << listing->scans.size()
      << " scans, " << listing->total_points << " points, " << listing->meshes << " meshes, "
      << listing->plans << " plans, " << listing->telemetry << " telemetry samples (schema version "
      << listing->schema_version << ")\n";
  if (!listing->missions.empty()) {
    out << std::left << std::setw(4) << "id" << std::setw(16) << "mission" << std::setw(14)
        << "status" << std::right << std::setw(7) << "scans" << std::setw(7) << "plans"
        << std::setw(10) << "segments" << std::setw(12) << "driven_m"
        << "  outcome\n";
    for (const auto& m : listing->missions) {
      out << std::left << std::setw(4) << m.mission.id << std::setw(16) << Esc(m.mission.name)
          << std::setw(14)
          << (m.mission.kind == db::MissionKind::kImported ? std::string_view("imported")
                                                           : db::ToString(m.mission.status))
          << std::right << std::setw(7) << m.scans << std::setw(7) << m.plans << std::setw(10)
          << m.segments_driven << std::setw(12) << Fixed(m.distance_driven_m, 1) << "  "
          << Esc(m.mission.outcome) << "\n";
    }
  }
  if (listing->scans.empty()) return;
  out << std::left << std::setw(4) << "id" << std::setw(24) << "origin" << std::setw(7) << "rover"
      << std::right << std::setw(9) << "points" << std::setw(11) << "grid" << std::setw(10)
      << "scan_s"
      << "  scanner at (x, y, z) m\n";
  for (const auto& s : listing->scans) {
    const Pose3& T = s.stats.T_map_scanner_true.value_or(s.stats.T_map_scanner_estimated);
    std::ostringstream grid;
    grid << s.stats.grid.rows << "x" << s.stats.grid.cols;
    out << std::left << std::setw(4) << s.archive_id << std::setw(24) << Esc(s.origin.origin)
        << std::setw(7)
        << (s.origin.rover_scan_id >= 0 ? std::to_string(s.origin.rover_scan_id) : "-")
        << std::right << std::setw(9) << s.stats.points << std::setw(11) << grid.str()
        << std::setw(10) << Fixed(s.stats.acquisition_duration_s, 1) << "  ("
        << Fixed(T.translation().x(), 2) << ", " << Fixed(T.translation().y(), 2) << ", "
        << Fixed(T.translation().z(), 2) << ")\n";
  }
}

struct ArchiveShowOptions {
  std::string archive;
  std::string kind;
  int64_t id = -1;
  bool json = false;
};

void RunArchiveShow(const ArchiveShowOptions& o, CommandContext& ctx) {
  if (o.kind != "audit" && o.id < 0) {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument("archive show " + o.kind + ": give its archive id"));
    return;
  }
  auto archive = OpenArchiveForReading(o.archive);
  if (!archive.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, archive.error());
    return;
  }
  std::ostream& out = *ctx.out;
  const auto fail = [&](const Error& e) { ctx.Fail(o.json, ExitCodeFor(e), e); };
  if (o.kind == "mission") {
    auto summary = SummarizeMission(*archive, o.id);
    if (!summary.ok()) return fail(summary.error());
    auto events = archive->ListEvents(o.id);
    auto notes = archive->ListNotes(o.id);
    auto plans = archive->ListPlans(o.id);
    auto executions = archive->ListExecutions(o.id);
    if (!events.ok()) return fail(events.error());
    if (!notes.ok()) return fail(notes.error());
    if (!plans.ok()) return fail(plans.error());
    if (!executions.ok()) return fail(executions.error());
    if (o.json) {
      json j = MissionJson(*summary);
      j["mission_file"] = summary->mission.mission_file;
      json ev = json::array();
      for (const auto& e : *events) {
        ev.push_back(
            {{"stamp_unix_ns", ToUnixNanos(e.stamp)}, {"kind", e.kind}, {"message", e.message}});
      }
      j["event_list"] = std::move(ev);
      json nl = json::array();
      for (const auto& n : *notes) {
        nl.push_back(
            {{"stamp_unix_ns", ToUnixNanos(n.stamp)}, {"author", n.author}, {"text", n.text}});
      }
      j["note_list"] = std::move(nl);
      json ex = json::array();
      for (const auto& e : *executions) {
        ex.push_back({{"plan_id", e.plan_id},
                      {"segment_index", e.segment_index},
                      {"outcome", e.outcome},
                      {"distance_m", e.distance_m},
                      {"message", e.message}});
      }
      j["executions"] = std::move(ex);
      ctx.EmitJson(j);
      return;
    }
    const auto& m = summary->mission;
    out << "mission " << m.id << " '" << Esc(m.name) << "' on " << Esc(m.server) << ": "
        << db::ToString(m.status) << (m.outcome.empty() ? "" : " (" + Esc(m.outcome) + ")") << "\n"
        << "  " << summary->scans << " scans, " << summary->meshes << " meshes, " << summary->plans
        << " plans, " << summary->segments_driven << " segments driven ("
        << Fixed(summary->distance_driven_m, 1) << " m), " << summary->telemetry
        << " telemetry samples\n";
    for (const auto& g : m.goals) {
      out << "  goal " << g.index << ": (" << Fixed(g.x_m, 1) << ", " << Fixed(g.y_m, 1)
          << ") m within " << Fixed(g.tolerance_m, 1) << " m"
          << (g.reached_at ? ", reached" : ", not reached") << "\n";
    }
    for (const auto& e : *executions) {
      out << "  drove plan " << e.plan_id << " segment " << e.segment_index << ": "
          << (e.outcome.empty() ? "unfinished" : e.outcome) << ", " << Fixed(e.distance_m, 1)
          << " m" << (e.message.empty() ? "" : " (" + Esc(e.message) + ")") << "\n";
    }
    for (const auto& e : *events) out << "  [" << Esc(e.kind) << "] " << Esc(e.message) << "\n";
    for (const auto& n : *notes)
      out << "  note by " << Esc(n.author) << ": " << Esc(n.text) << "\n";
  } else if (o.kind == "scan") {
    auto scan = archive->GetScan(o.id);
    if (!scan.ok()) return fail(scan.error());
    if (o.json) {
      ctx.EmitJson(ScanJson(*scan));
      return;
    }
    const Pose3& T = scan->stats.T_map_scanner_estimated;
    out << "scan " << scan->archive_id << ": " << scan->stats.points << " points ("
        << scan->stats.grid.rows << " x " << scan->stats.grid.cols << " grid) from "
        << Esc(scan->origin.origin) << ", scanner at (" << Fixed(T.translation().x(), 2) << ", "
        << Fixed(T.translation().y(), 2) << ", " << Fixed(T.translation().z(), 2) << ") m\n";
  } else if (o.kind == "mesh") {
    auto meshes = archive->ListMeshes();
    if (!meshes.ok()) return fail(meshes.error());
    const db::Archive::MeshInfo* info = nullptr;
    for (const auto& m : *meshes) {
      if (m.record.id == o.id) info = &m;
    }
    if (info == nullptr) {
      return fail(NotFound("archive " + o.archive + ": no mesh " + std::to_string(o.id)));
    }
    if (o.json) {
      ctx.EmitJson({{"mesh_id", info->record.id},
                    {"mission_id", info->record.mission_id},
                    {"scan_id", info->record.scan_id},
                    {"rover_mesh_id", info->record.rover_mesh_id},
                    {"frame", info->record.frame},
                    {"t_map_mesh", PoseJson(info->record.T_map_mesh)},
                    {"vertices", info->vertices},
                    {"faces", info->faces},
                    {"compute_s", info->record.compute_s}});
      return;
    }
    out << "mesh " << info->record.id << ": " << info->vertices << " vertices, " << info->faces
        << " faces in the " << info->record.frame << " frame"
        << (info->record.scan_id >= 0 ? ", of scan " + std::to_string(info->record.scan_id) : "")
        << "\n";
  } else if (o.kind == "plan") {
    auto plan = archive->GetPlan(o.id);
    if (!plan.ok()) return fail(plan.error());
    auto approvals = archive->ListApprovals(o.id);
    if (!approvals.ok()) return fail(approvals.error());
    if (o.json) {
      json j = PlanJson(*plan);
      json a = json::array();
      for (const auto& r : *approvals) {
        a.push_back({{"segment_index", r.segment_index},
                     {"decision", std::string(db::ToString(r.decision))},
                     {"operator", r.operator_name},
                     {"policy", r.policy},
                     {"decided_unix_ns", ToUnixNanos(r.decided_at)},
                     {"segment_hash", r.segment_hash},
                     {"reason", r.reason}});
      }
      j["approvals"] = std::move(a);
      ctx.EmitJson(j);
      return;
    }
    out << "plan " << plan->id << " (" << Esc(plan->cost_function)
        << "): " << Fixed(plan->length_m, 1) << " m in " << plan->segments.size()
        << " segments, from (" << Fixed(plan->start_map.x(), 1) << ", "
        << Fixed(plan->start_map.y(), 1) << ") to (" << Fixed(plan->goal_map.x(), 1) << ", "
        << Fixed(plan->goal_map.y(), 1) << ") m\n";
    for (const auto& s : plan->segments) {
      out << "  segment " << s.index << ": " << Fixed(s.length_m, 1) << " m, max slope "
          << Fixed(RadToDeg(s.max_slope_rad), 1) << " deg, hash " << s.segment_hash << "\n";
    }
    for (const auto& r : *approvals) {
      out << "  segment " << r.segment_index << " " << db::ToString(r.decision) << " by "
          << Esc(r.operator_name) << " (" << Esc(r.policy) << ")"
          << (r.reason.empty() ? "" : ": " + Esc(r.reason)) << "\n";
    }
  } else if (o.kind == "audit") {
    auto records = archive->ListAudit(o.id);
    if (!records.ok()) return fail(records.error());
    if (o.json) {
      json list = json::array();
      for (const auto& a : *records) {
        list.push_back({{"origin", a.origin},
                        {"rover_sequence", a.rover_sequence},
                        {"unix_ns", a.unix_ns},
                        {"rover_ns", ToUnixNanos(a.rover_stamp)},
                        {"mission_id", a.mission_id >= 0 ? json(a.mission_id) : json(nullptr)},
                        {"principal", a.principal.empty() ? json(nullptr) : json(a.principal)},
                        {"role", a.role},
                        {"auth_method", a.auth_method},
                        {"peer", a.peer},
                        {"method", a.method},
                        {"request_id", a.request_id},
                        {"request_sha256", a.request_sha256},
                        {"code", a.code},
                        {"message", a.message}});
      }
      ctx.EmitJson({{"audit", std::move(list)}});
      return;
    }
    out << records->size() << " audit records"
        << (o.id >= 0 ? " of mission " + std::to_string(o.id) : "") << "\n";
    for (const auto& a : *records) {
      out << "  " << Esc(a.origin) << " #" << a.rover_sequence << " " << UtcTime(a.unix_ns) << " "
          << (a.principal.empty()
                  ? std::string("(unauthenticated)")
                  : Esc(a.principal) + " (" + Esc(a.role) + ", " + Esc(a.auth_method) + ")")
          << " " << Esc(a.method.substr(a.method.rfind('.') + 1)) << " -> " << Esc(a.code)
          << (a.message.empty() ? "" : ": " + Esc(a.message)) << "\n";
    }
  } else {  // map
    auto map = archive->GetMap(o.id);
    if (!map.ok()) return fail(map.error());
    if (o.json) {
      json scans = json::array();
      for (const auto& s : map->scans) {
        scans.push_back({{"scan_id", s.scan_id}, {"t_map_scanner", PoseJson(s.T_map_scanner)}});
      }
      ctx.EmitJson({{"map_id", map->id},
                    {"mission_id", map->mission_id},
                    {"rover_map_version", map->rover_map_version},
                    {"scans", std::move(scans)}});
      return;
    }
    out << "map " << map->id << " (rover map version " << map->rover_map_version
        << "): " << map->scans.size() << " scans\n";
    for (const auto& s : map->scans) {
      const Eigen::Vector3d t = s.T_map_scanner.translation();
      out << "  scan " << s.scan_id << " at (" << Fixed(t.x(), 2) << ", " << Fixed(t.y(), 2) << ", "
          << Fixed(t.z(), 2) << ") m, yaw " << Fixed(RadToDeg(YawOf(s.T_map_scanner)), 1)
          << " deg\n";
    }
  }
}

struct ArchiveExportOptions {
  std::string archive;
  std::string kind;
  int64_t id = -1;
  std::string out;
  bool map_frame = false;
  int64_t from_ns = std::numeric_limits<int64_t>::min();
  int64_t to_ns = std::numeric_limits<int64_t>::max();
  bool json = false;
};

// An imported log as the CSVs `estimate` and `evaluate` read, into the folder `out`: IMU.csv,
// WHEELS.csv, GPS.csv (local ENU about the first fix), ODOM.csv (the robot's own odometry pose)
// and ROBOT.yaml (the robot file it was imported with). Times from the first IMU stamp.
Result<ExportReport> ExportLogCsvs(db::Archive& archive, int64_t mission_id,
                                   const std::string& out) {
  auto info = archive.GetImportedLogInfo(mission_id);
  if (!info.ok()) return info.error();
  auto log = archive.LoadImportedLog(mission_id, false);
  if (!log.ok()) return log.error();
  auto robot = estimation::ParseRobotYaml(info->robot_file, "the archived robot file");
  if (!robot.ok()) return robot.error();
  TM_RETURN_IF_ERROR(estimation::ResolveMountings(*log, *robot));
  auto ls = estimation::StreamsFromLog(*log, *robot);
  if (!ls.ok()) return ls.error();
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return Unavailable(out + ": cannot create the folder: " + ec.message());
  const std::filesystem::path dir(out);
  TM_RETURN_IF_ERROR(estimation::WriteImuInputsCsv(dir / "IMU.csv", ls->streams.imu));
  if (!ls->streams.wheels.empty()) {
    TM_RETURN_IF_ERROR(estimation::WriteWheelCsv(dir / "WHEELS.csv", ls->streams.wheels));
  }
  if (!ls->gps_track.empty()) {
    TM_RETURN_IF_ERROR(estimation::WriteTrackCsv(dir / "GPS.csv", ls->gps_track));
  }
  if (!ls->wheel_odometry.empty()) {
    TM_RETURN_IF_ERROR(estimation::WriteTrackCsv(dir / "ODOM.csv", ls->wheel_odometry));
  }
  std::FILE* f = std::fopen((dir / "ROBOT.yaml").string().c_str(), "w");
  if (f == nullptr) return Unavailable((dir / "ROBOT.yaml").string() + ": cannot open for writing");
  std::fputs(info->robot_file.c_str(), f);
  if (std::fclose(f) != 0) return Unavailable((dir / "ROBOT.yaml").string() + ": write failed");
  ExportReport report;
  report.rows = static_cast<int64_t>(ls->streams.imu.size());
  return report;
}

void RunArchiveExport(const ArchiveExportOptions& o, CommandContext& ctx) {
  auto archive = OpenArchiveForReading(o.archive);
  if (!archive.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, archive.error());
    return;
  }
  Result<ExportReport> report = Internal("unreachable");
  if (o.kind == "scan") {
    report = ExportScanPly(*archive, o.id, o.out);
  } else if (o.kind == "mesh") {
    report = ExportMeshPly(*archive, o.id, o.out, o.map_frame);
  } else if (o.kind == "log") {
    report = ExportLogCsvs(*archive, o.id, o.out);
  } else if (o.kind == "telemetry") {
    report =
        ExportTelemetryCsv(*archive, o.id, FromUnixNanos(o.from_ns), FromUnixNanos(o.to_ns), o.out);
  } else {
    report = ExportPathCsv(*archive, o.id, o.out);
  }
  if (!report.ok()) {
    ctx.Fail(o.json, ExitCodeFor(report.error()), report.error());
    return;
  }
  if (o.json) {
    ctx.EmitJson({{"archive", o.archive},
                  {"kind", o.kind},
                  {"id", o.id},
                  {"out", o.out},
                  {"rows", report->rows}});
    return;
  }
  const char* unit = o.kind == "scan"        ? " points"
                     : o.kind == "mesh"      ? " faces"
                     : o.kind == "telemetry" ? " samples"
                     : o.kind == "log"       ? " IMU rows"
                                             : " rows";
  *ctx.out << o.kind << " " << o.id << " -> " << o.out << " (" << report->rows << unit << ")\n";
}

struct ArchiveNoteOptions {
  std::string archive;
  int64_t mission_id = -1;
  std::string author;
  std::string text;
  bool json = false;
};

void RunArchiveNote(const ArchiveNoteOptions& o, CommandContext& ctx) {
  for (const Status& s : {CheckText("--author", o.author, kNameLimit),
                          CheckText("text", o.text, TextLimit{4096, false, true})}) {
    if (!s.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, s.error());
      return;
    }
  }
  db::ArchiveOptions options;
  options.create_if_missing = false;
  auto archive = db::Archive::Open(o.archive, options);
  if (!archive.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, archive.error());
    return;
  }
  auto id = archive->AddNote({-1, o.mission_id, Now(), o.author, o.text});
  if (!id.ok()) {
    // A mission that does not exist fails the foreign key: bad input too.
    ctx.Fail(o.json, ExitCode::kBadInput, id.error());
    return;
  }
  if (o.json) {
    ctx.EmitJson({{"archive", o.archive}, {"note_id", *id}});
    return;
  }
  *ctx.out << "note " << *id << " added to " << o.archive << "\n";
}

}  // namespace

void AddArchiveCommands(CLI::App& app, CommandContext& ctx) {
  auto* group = app.add_subcommand("archive", "browse the ground archive");
  group->require_subcommand(1);

  auto ls_options = std::make_shared<ArchiveLsOptions>();
  auto* ls = group->add_subcommand("ls", "list the missions and scans in an archive");
  ls->add_option("--archive", ls_options->archive, "archive file (.db)")->required();
  ls->add_flag("--json", ls_options->json, "machine-readable output");
  ls->callback([ls_options, &ctx] { RunArchiveLs(*ls_options, ctx); });

  auto show_options = std::make_shared<ArchiveShowOptions>();
  auto* show = group->add_subcommand(
      "show", "show one mission, scan, mesh, plan or map, or the audit trail (of a mission)");
  show->add_option("--archive", show_options->archive, "archive file (.db)")->required();
  show->add_option("kind", show_options->kind, "mission, scan, mesh, plan, map or audit")
      ->required()
      ->check(CLI::IsMember({"mission", "scan", "mesh", "plan", "map", "audit"}));
  show->add_option("id", show_options->id, "its archive id (audit: a mission's, or all)");
  show->add_flag("--json", show_options->json, "machine-readable output");
  show->callback([show_options, &ctx] { RunArchiveShow(*show_options, ctx); });

  auto export_options = std::make_shared<ArchiveExportOptions>();
  auto* exp = group->add_subcommand(
      "export",
      "write a scan or mesh to PLY, a mission's telemetry or traverse path to CSV, an imported "
      "log to the CSVs estimate reads");
  exp->add_option("--archive", export_options->archive, "archive file (.db)")->required();
  exp->add_option("kind", export_options->kind, "scan, mesh, telemetry, path or log")
      ->required()
      ->check(CLI::IsMember({"scan", "mesh", "telemetry", "path", "log"}));
  exp->add_option("id", export_options->id,
                  "the scan's or mesh's archive id; for telemetry and path the mission's")
      ->required();
  exp->add_option("--out", export_options->out,
                  "output file (.ply or .csv); for log a folder (IMU.csv, WHEELS.csv, GPS.csv, "
                  "ODOM.csv, ROBOT.yaml)")
      ->required();
  exp->add_flag("--map-frame", export_options->map_frame,
                "mesh: move the vertices into the map frame");
  exp->add_option("--from", export_options->from_ns, "telemetry: first stamp, Unix ns");
  exp->add_option("--to", export_options->to_ns, "telemetry: last stamp, Unix ns");
  exp->add_flag("--json", export_options->json, "machine-readable output");
  exp->callback([export_options, &ctx] { RunArchiveExport(*export_options, ctx); });

  auto note_options = std::make_shared<ArchiveNoteOptions>();
  auto* note = group->add_subcommand("note", "add an operator note to an archive");
  note->add_option("--archive", note_options->archive, "archive file (.db)")->required();
  note->add_option("--mission", note_options->mission_id, "the mission it is about");
  note->add_option("--author", note_options->author, "who writes it")->required();
  note->add_option("text", note_options->text, "the note")->required();
  note->add_flag("--json", note_options->json, "machine-readable output");
  note->callback([note_options, &ctx] { RunArchiveNote(*note_options, ctx); });
}

}  // namespace terramesh::ground
