#include "db/archive.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <sstream>
#include <system_error>

#include "db/blob_codec.hpp"

namespace terramesh::db {
namespace {

using internal::PoseBytes;
using internal::PoseFromBytes;
using internal::Prefixed;
using internal::ToBytes;

// Migration 1: the first schema (scans and their points).
constexpr std::string_view kMigration1 = R"sql(
CREATE TABLE schema_version (
  version INTEGER PRIMARY KEY,
  applied_unix_ns INTEGER NOT NULL,
  description TEXT NOT NULL
);
CREATE TABLE scans (
  id INTEGER PRIMARY KEY,
  stamp_unix_ns INTEGER NOT NULL,
  source TEXT NOT NULL,
  points INTEGER NOT NULL CHECK (points >= 0),
  grid_rows INTEGER NOT NULL,
  grid_cols INTEGER NOT NULL,
  azimuth_min_rad REAL NOT NULL,
  elevation_min_rad REAL NOT NULL,
  azimuth_step_rad REAL NOT NULL,
  elevation_step_rad REAL NOT NULL,
  acquisition_duration_s REAL NOT NULL,
  t_map_scanner_true BLOB,
  t_map_scanner_estimated BLOB NOT NULL,
  archived_unix_ns INTEGER NOT NULL
);
CREATE TABLE scan_points (
  scan_id INTEGER PRIMARY KEY REFERENCES scans(id) ON DELETE CASCADE,
  xyz_m BLOB NOT NULL,
  row_col BLOB NOT NULL,
  intensity BLOB,
  time_offset_s BLOB
);
)sql";

// Migration 2: provenance of each scan (where it came from, its id there, its CRC-32).
constexpr std::string_view kMigration2 = R"sql(
ALTER TABLE scans ADD COLUMN origin TEXT NOT NULL DEFAULT '';
ALTER TABLE scans ADD COLUMN rover_scan_id INTEGER;
ALTER TABLE scans ADD COLUMN points_crc32 INTEGER NOT NULL DEFAULT 0;
CREATE INDEX scans_by_stamp ON scans(stamp_unix_ns);
)sql";

// Migration 3: missions and everything a traverse produces. Rows that come from the
// rover carry an optional request_id (unique when set) so a retried write stores nothing twice.
constexpr std::string_view kMigration3 = R"sql(
CREATE TABLE missions (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  mission_file TEXT NOT NULL,
  file_hash TEXT NOT NULL,
  uid TEXT NOT NULL DEFAULT '',
  server TEXT NOT NULL,
  started_unix_ns INTEGER NOT NULL,
  ended_unix_ns INTEGER,
  status TEXT NOT NULL CHECK (status IN ('running', 'goal_reached', 'failed', 'aborted')),
  outcome TEXT NOT NULL DEFAULT ''
);
CREATE INDEX missions_by_hash ON missions(file_hash, status);
CREATE TABLE mission_goals (
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  goal_index INTEGER NOT NULL CHECK (goal_index >= 0),
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  tolerance_m REAL NOT NULL CHECK (tolerance_m > 0),
  reached_unix_ns INTEGER,
  PRIMARY KEY (mission_id, goal_index)
);
ALTER TABLE scans ADD COLUMN mission_id INTEGER REFERENCES missions(id);
ALTER TABLE scans ADD COLUMN request_id TEXT;
CREATE UNIQUE INDEX scans_by_request ON scans(request_id);
CREATE INDEX scans_by_mission ON scans(mission_id);
CREATE TABLE meshes (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  scan_id INTEGER REFERENCES scans(id),
  rover_mesh_id INTEGER,
  request_id TEXT UNIQUE,
  created_unix_ns INTEGER NOT NULL,
  frame TEXT NOT NULL CHECK (frame IN ('map', 'scanner')),
  t_map_mesh BLOB NOT NULL,
  vertices INTEGER NOT NULL CHECK (vertices >= 0),
  faces INTEGER NOT NULL CHECK (faces >= 0),
  vertex_xyz_m BLOB NOT NULL,
  face_vertices BLOB NOT NULL,
  face_source BLOB,
  compute_s REAL NOT NULL DEFAULT 0
);
CREATE INDEX meshes_by_mission ON meshes(mission_id);
CREATE TABLE maps (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  rover_map_version INTEGER,
  request_id TEXT UNIQUE,
  created_unix_ns INTEGER NOT NULL
);
CREATE TABLE map_scans (
  map_id INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  scan_id INTEGER NOT NULL REFERENCES scans(id),
  t_map_scanner BLOB NOT NULL,
  PRIMARY KEY (map_id, scan_id)
);
CREATE TABLE plans (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  rover_plan_id INTEGER,
  request_id TEXT UNIQUE,
  created_unix_ns INTEGER NOT NULL,
  cost_function TEXT NOT NULL,
  start_x_m REAL NOT NULL, start_y_m REAL NOT NULL, start_z_m REAL NOT NULL,
  goal_x_m REAL NOT NULL, goal_y_m REAL NOT NULL, goal_z_m REAL NOT NULL,
  length_m REAL NOT NULL,
  cost REAL NOT NULL,
  map_version INTEGER
);
CREATE INDEX plans_by_mission ON plans(mission_id);
CREATE TABLE plan_cost_parameters (
  plan_id INTEGER NOT NULL REFERENCES plans(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (plan_id, name)
);
CREATE TABLE plan_segments (
  plan_id INTEGER NOT NULL REFERENCES plans(id) ON DELETE CASCADE,
  segment_index INTEGER NOT NULL CHECK (segment_index >= 0),
  waypoints INTEGER NOT NULL CHECK (waypoints >= 0),
  waypoints_m BLOB NOT NULL,
  length_m REAL NOT NULL,
  max_slope_rad REAL NOT NULL,
  cost REAL NOT NULL,
  segment_hash TEXT NOT NULL,
  PRIMARY KEY (plan_id, segment_index)
);
CREATE TABLE approvals (
  id INTEGER PRIMARY KEY,
  plan_id INTEGER NOT NULL,
  segment_index INTEGER NOT NULL,
  decision TEXT NOT NULL CHECK (decision IN ('approved', 'rejected')),
  operator TEXT NOT NULL,
  policy TEXT NOT NULL,
  decided_unix_ns INTEGER NOT NULL,
  segment_hash TEXT NOT NULL,
  reason TEXT NOT NULL DEFAULT '',
  request_id TEXT UNIQUE,
  FOREIGN KEY (plan_id, segment_index) REFERENCES plan_segments(plan_id, segment_index)
    ON DELETE CASCADE
);
CREATE INDEX approvals_by_plan ON approvals(plan_id, segment_index);
CREATE TABLE executions (
  id INTEGER PRIMARY KEY,
  plan_id INTEGER NOT NULL,
  segment_index INTEGER NOT NULL,
  request_id TEXT UNIQUE,
  started_unix_ns INTEGER NOT NULL,
  ended_unix_ns INTEGER,
  outcome TEXT NOT NULL DEFAULT '',
  distance_m REAL NOT NULL DEFAULT 0,
  t_map_base_estimated_end BLOB,
  t_map_base_true_end BLOB,
  message TEXT NOT NULL DEFAULT '',
  FOREIGN KEY (plan_id, segment_index) REFERENCES plan_segments(plan_id, segment_index)
    ON DELETE CASCADE
);
CREATE INDEX executions_by_plan ON executions(plan_id, segment_index);
CREATE TABLE telemetry (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER NOT NULL REFERENCES missions(id),
  rover_session INTEGER NOT NULL DEFAULT 0,
  stamp_unix_ns INTEGER NOT NULL,
  state TEXT NOT NULL,
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  roll_rad REAL NOT NULL, pitch_rad REAL NOT NULL, yaw_rad REAL NOT NULL,
  true_x_m REAL, true_y_m REAL, true_z_m REAL,
  true_roll_rad REAL, true_pitch_rad REAL, true_yaw_rad REAL,
  speed_mps REAL NOT NULL,
  yaw_rate_radps REAL NOT NULL,
  cross_track_error_m REAL NOT NULL,
  heading_error_rad REAL NOT NULL,
  position_sigma_m REAL NOT NULL,
  UNIQUE (mission_id, rover_session, stamp_unix_ns)
);
CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  stamp_unix_ns INTEGER NOT NULL,
  kind TEXT NOT NULL,
  message TEXT NOT NULL,
  request_id TEXT UNIQUE
);
CREATE INDEX events_by_mission ON events(mission_id, stamp_unix_ns);
CREATE TABLE notes (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  stamp_unix_ns INTEGER NOT NULL,
  author TEXT NOT NULL,
  text TEXT NOT NULL
);
)sql";

// Migration 4: the rovers' audit trails (who called what, and how it ended).
constexpr std::string_view kMigration4 = R"sql(
CREATE TABLE audit (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  origin TEXT NOT NULL,
  rover_sequence INTEGER NOT NULL,
  rover_stamp_ns INTEGER NOT NULL,
  unix_ns INTEGER NOT NULL,
  principal TEXT NOT NULL,
  role TEXT NOT NULL,
  auth_method TEXT NOT NULL,
  peer TEXT NOT NULL,
  method TEXT NOT NULL,
  request_id TEXT NOT NULL,
  request_sha256 TEXT NOT NULL,
  code TEXT NOT NULL,
  message TEXT NOT NULL,
  UNIQUE (origin, rover_sequence, unix_ns)
);
CREATE INDEX audit_by_mission ON audit(mission_id, unix_ns);
CREATE INDEX audit_by_principal ON audit(principal, unix_ns);
)sql";

// Migration 5: robots' logs imported from bags (a mission of kind 'imported' with its topics,
// its decoded message streams and its point clouds).
constexpr std::string_view kMigration5 = R"sql(
ALTER TABLE missions ADD COLUMN kind TEXT NOT NULL DEFAULT 'traverse'
  CHECK (kind IN ('traverse', 'imported'));
CREATE TABLE imported_logs (
  mission_id INTEGER PRIMARY KEY REFERENCES missions(id) ON DELETE CASCADE,
  source TEXT NOT NULL,
  format TEXT NOT NULL CHECK (format IN ('ros1', 'ros2')),
  source_bytes INTEGER NOT NULL,
  robot_name TEXT NOT NULL,
  robot_file TEXT NOT NULL
);
CREATE TABLE imported_topics (
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  topic TEXT NOT NULL,
  message_type TEXT NOT NULL,
  role TEXT NOT NULL,
  messages INTEGER NOT NULL CHECK (messages >= 0),
  imported INTEGER NOT NULL CHECK (imported >= 0),
  first_stamp_ns INTEGER NOT NULL,
  last_stamp_ns INTEGER NOT NULL,
  non_monotone_stamps INTEGER NOT NULL,
  frame_ids TEXT NOT NULL,
  bytes INTEGER NOT NULL,
  PRIMARY KEY (mission_id, topic)
);
CREATE TABLE imported_streams (
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  role TEXT NOT NULL,
  records INTEGER NOT NULL CHECK (records >= 0),
  data BLOB NOT NULL,
  PRIMARY KEY (mission_id, role)
);
CREATE TABLE imported_clouds (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  topic TEXT NOT NULL,
  stamp_ns INTEGER NOT NULL,
  record_ns INTEGER NOT NULL,
  frame_id TEXT NOT NULL,
  height INTEGER NOT NULL,
  width INTEGER NOT NULL,
  dropped_non_finite INTEGER NOT NULL,
  points BLOB NOT NULL,
  intensity BLOB
);
CREATE INDEX imported_clouds_by_mission ON imported_clouds(mission_id, stamp_ns);
)sql";

constexpr std::string_view kMigrationDescription[] = {
    "",
    "scans and scan_points",
    "scan provenance: origin, rover_scan_id, points_crc32",
    "missions, meshes, maps, plans, approvals, executions, telemetry, events, notes",
    "audit: the rovers' audit trails",
    "imported robot logs: missions.kind, imported_logs, imported_topics, imported_streams, "
    "imported_clouds"};

std::string Hex(int64_t v) {
  std::ostringstream s;
  s << "0x" << std::hex << v;
  return s.str();
}

constexpr std::string_view kSelectScan =
    "SELECT id, stamp_unix_ns, source, points, grid_rows, grid_cols, azimuth_min_rad, "
    "elevation_min_rad, azimuth_step_rad, elevation_step_rad, acquisition_duration_s, "
    "t_map_scanner_true, t_map_scanner_estimated, archived_unix_ns, origin, rover_scan_id, "
    "points_crc32, mission_id, request_id FROM scans";

Result<ArchivedScan> RowToArchivedScan(const Statement& s) {
  ArchivedScan a;
  a.archive_id = s.ColumnInt64(0);
  const std::string what = "scan " + std::to_string(a.archive_id);
  ScanStats& st = a.stats;
  st.scan_id = a.archive_id;
  st.stamp = FromUnixNanos(s.ColumnInt64(1));
  st.source = s.ColumnText(2);
  st.points = s.ColumnInt64(3);
  st.grid.rows = static_cast<int32_t>(s.ColumnInt64(4));
  st.grid.cols = static_cast<int32_t>(s.ColumnInt64(5));
  st.grid.azimuth_min_rad = s.ColumnDouble(6);
  st.grid.elevation_min_rad = s.ColumnDouble(7);
  st.grid.azimuth_step_rad = s.ColumnDouble(8);
  st.grid.elevation_step_rad = s.ColumnDouble(9);
  st.acquisition_duration_s = s.ColumnDouble(10);
  if (!s.ColumnIsNull(11)) {
    auto T = PoseFromBytes(s.ColumnBlob(11), what + " t_map_scanner_true");
    if (!T.ok()) return T.error();
    st.T_map_scanner_true = *T;
  }
  auto T_est = PoseFromBytes(s.ColumnBlob(12), what + " t_map_scanner_estimated");
  if (!T_est.ok()) return T_est.error();
  st.T_map_scanner_estimated = *T_est;
  a.archived_at = FromUnixNanos(s.ColumnInt64(13));
  a.origin.origin = s.ColumnText(14);
  a.origin.rover_scan_id = s.ColumnIsNull(15) ? -1 : s.ColumnInt64(15);
  st.points_crc32 = static_cast<uint32_t>(s.ColumnInt64(16));
  a.origin.mission_id = s.ColumnIsNull(17) ? -1 : s.ColumnInt64(17);
  a.origin.request_id = s.ColumnText(18);
  return a;
}

// Whether this process may write the file and create files next to it (-wal, -shm).
bool CanWriteNextTo(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  return access(path.c_str(), W_OK) == 0 && access(dir.c_str(), W_OK) == 0;
}

// "file:/a/b.db?immutable=1" with the path percent-encoded where a URI needs it.
std::string ImmutableUri(const std::string& path) {
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '%' || c == '?' || c == '#' || static_cast<unsigned char>(c) < 0x20) {
      static constexpr char kHex[] = "0123456789ABCDEF";
      const auto u = static_cast<unsigned char>(c);
      uri += '%';
      uri += kHex[u >> 4];
      uri += kHex[u & 0xF];
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

}  // namespace

std::string_view MigrationSql(int version) {
  TM_CHECK(version >= 1 && version <= kArchiveSchemaVersion) << "version=" << version;
  switch (version) {
    case 1:
      return kMigration1;
    case 2:
      return kMigration2;
    case 3:
      return kMigration3;
    case 4:
      return kMigration4;
    default:
      return kMigration5;
  }
}

Result<Archive> Archive::Open(const std::string& path, const ArchiveOptions& options) {
  TM_CHECK(options.target_schema_version >= 1 &&
           options.target_schema_version <= kArchiveSchemaVersion)
      << "target_schema_version=" << options.target_schema_version;
  const bool in_memory = path == ":memory:";
  bool existed = false;
  if (!in_memory) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (std::filesystem::is_directory(status)) {
      return InvalidArgument("archive " + path + ": is a directory");
    }
    existed = std::filesystem::exists(status);
    if (!existed && !options.create_if_missing) {
      return NotFound("archive " + path + ": no such file");
    }
    if (!existed && options.read_only) {
      return NotFound("archive " + path + ": no such file (opened read-only)");
    }
    if (existed && !std::filesystem::is_regular_file(status)) {
      // A FIFO would block the open forever, a device would be overwritten.
      return InvalidArgument("archive " + path + ": not a regular file (a FIFO, socket or device)");
    }
    if (existed && options.read_only && std::filesystem::file_size(path, ec) == 0 && !ec) {
      return InvalidArgument("archive " + path + ": an empty file, not an archive");
    }
    if (!existed) {
      // Created owner-only before SQLite opens it (its -wal and -shm files take the same mode).
      const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
      if (fd < 0) {
        return FailedPrecondition("archive " + path + ": cannot create it (" +
                                  std::strerror(errno) + ")");
      }
      ::close(fd);
    }
  }
  int flags = options.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  flags |= SQLITE_OPEN_NOFOLLOW;
  auto db = Database::Open(path, flags);
  if (!db.ok()) return Prefixed(path, db.error());
  if (!options.read_only && !in_memory && sqlite3_db_readonly(db->handle(), "main") == 1) {
    // SQLite falls back to read-only when the file is write-protected; say so now rather than
    // at the first write of a mission.
    return FailedPrecondition("archive " + path +
                              ": the file is read-only (no write permission); make it writable "
                              "or open it read-only to browse it");
  }
  Archive archive(std::move(*db));
  archive.read_only_ = options.read_only;
  Status initialised = archive.Initialise(options, existed);
  if (initialised.ok()) return archive;
  if (options.read_only && !in_memory && !CanWriteNextTo(path)) {
    // A WAL archive needs its -shm file to be read; on a write-protected file in a
    // write-protected folder nobody can be writing it, so SQLite may read it as immutable.
    auto frozen = Database::Open(ImmutableUri(path), flags | SQLITE_OPEN_URI, path);
    if (frozen.ok()) {
      Archive immutable(std::move(*frozen));
      immutable.read_only_ = true;
      if (immutable.Initialise(options, existed).ok()) return immutable;
    }
  }
  return initialised.error();
}

Status Archive::WritableCurrent(std::string_view what) const {
  if (read_only_) {
    return FailedPrecondition("archive " + path() + ": opened read-only: " + std::string(what) +
                              " cannot write");
  }
  if (schema_version_ != kArchiveSchemaVersion) {
    return FailedPrecondition("archive " + path() + ": schema version " +
                              std::to_string(schema_version_) + " (opened below this build's " +
                              std::to_string(kArchiveSchemaVersion) + "): " + std::string(what) +
                              " cannot write");
  }
  return Status::Ok();
}

Status Archive::Initialise(const ArchiveOptions& options, bool existed) {
  const std::string& file = db_.path();
  // The first read of the header: a file that is not SQLite fails here (SQLITE_NOTADB).
  auto app_id = db_.QueryInt("PRAGMA application_id");
  if (!app_id.ok()) {
    return DataLoss("archive " + file + ": not a readable SQLite database (" +
                    app_id.error().message + ")");
  }
  auto tables = db_.QueryTexts("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  if (!tables.ok()) {
    return DataLoss("archive " + file + ": unreadable schema (" + tables.error().message + ")");
  }
  if (*app_id != kArchiveApplicationId) {
    if (!tables->empty() || *app_id != 0) {
      std::string names;
      for (const auto& t : *tables) names += (names.empty() ? "" : ", ") + t;
      return InvalidArgument("archive " + file +
                             ": not a Terramesh archive (SQLite application_id " + Hex(*app_id) +
                             ", expected " + Hex(kArchiveApplicationId) +
                             "; tables: " + (names.empty() ? "none" : names) + ")");
    }
    opened_at_version_ = 0;  // an empty database: a new archive
  } else {
    auto version = db_.QueryInt("SELECT COALESCE(MAX(version), 0) FROM schema_version");
    if (!version.ok()) {
      return DataLoss("archive " + file +
                      ": a Terramesh archive without a readable "
                      "schema_version table (" +
                      version.error().message + ")");
    }
    opened_at_version_ = static_cast<int>(*version);
  }
  if (existed && options.quick_check) {
    auto check = db_.QueryTexts("PRAGMA quick_check");
    if (!check.ok()) {
      return DataLoss("archive " + file + ": damaged (" + check.error().message + ")");
    }
    if (check->empty() || check->front() != "ok") {
      return DataLoss("archive " + file + ": damaged (quick_check: " +
                      (check->empty() ? std::string("no answer") : check->front()) + ")");
    }
  }
  if (opened_at_version_ > kArchiveSchemaVersion) {
    return FailedPrecondition("archive " + file + ": schema version " +
                              std::to_string(opened_at_version_) + " is newer than this build's " +
                              std::to_string(kArchiveSchemaVersion) + "; use a newer ground_app");
  }
  schema_version_ = opened_at_version_;
  TM_RETURN_IF_ERROR(db_.Exec("PRAGMA foreign_keys = ON"));
  TM_RETURN_IF_ERROR(db_.Exec("PRAGMA busy_timeout = 5000"));
  if (!options.read_only) {
    // WAL: readers do not block the writer; FULL: a reported commit survives a power cut.
    TM_RETURN_IF_ERROR(db_.Exec("PRAGMA journal_mode = WAL"));
    TM_RETURN_IF_ERROR(db_.Exec("PRAGMA synchronous = FULL"));
  }
  if (schema_version_ < options.target_schema_version) {
    if (options.read_only) {
      return FailedPrecondition("archive " + file + ": schema version " +
                                std::to_string(schema_version_) + " needs migrating to " +
                                std::to_string(options.target_schema_version) +
                                "; open it writable");
    }
    TM_RETURN_IF_ERROR(Migrate(schema_version_, options.target_schema_version));
  }
  return Status::Ok();
}

Status Archive::Migrate(int from, int to) {
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(db_.path(), tx.error());
  for (int v = from + 1; v <= to; ++v) {
    Status s = db_.Exec(MigrationSql(v));
    if (!s.ok()) return Prefixed(db_.path(), s.error());
    auto insert = db_.Prepare(
        "INSERT INTO schema_version (version, applied_unix_ns, description) VALUES (?, ?, ?)");
    if (!insert.ok()) return Prefixed(db_.path(), insert.error());
    TM_RETURN_IF_ERROR(insert->BindInt64(1, v));
    TM_RETURN_IF_ERROR(insert->BindInt64(2, ToUnixNanos(Now())));
    TM_RETURN_IF_ERROR(insert->BindText(3, kMigrationDescription[v]));
    auto done = insert->Step();
    if (!done.ok()) return Prefixed(db_.path(), done.error());
  }
  if (from == 0) {
    TM_RETURN_IF_ERROR(
        db_.Exec("PRAGMA application_id = " + std::to_string(kArchiveApplicationId)));
  }
  TM_RETURN_IF_ERROR(tx->Commit());
  schema_version_ = to;
  return Status::Ok();
}

Result<int64_t> Archive::AddScan(const Scan& scan, const ScanOrigin& origin,
                                 uint32_t expected_crc32) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddScan"));
  if (Status v = scan.Validate(); !v.ok()) {
    return InvalidArgument("archive " + path() +
                           ": refusing an invalid scan: " + v.error().message);
  }
  const uint32_t points_crc32 = ScanPointsCrc32(scan);
  if (expected_crc32 != 0 && expected_crc32 != points_crc32) {
    char text[96];
    std::snprintf(text, sizeof text, "CRC-32 of the points is %08x, the source reported %08x",
                  points_crc32, expected_crc32);
    return DataLoss("archive " + path() + ": refusing scan " + std::to_string(scan.id) + " (" +
                    scan.source + "): " + text + " (nothing stored)");
  }
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  if (!origin.request_id.empty()) {
    auto existing = FindByRequestId("scans", origin.request_id);
    if (!existing.ok()) return existing.error();
    if (*existing >= 0) return *existing;  // stored by an earlier try: nothing to do
  }
  auto insert = db_.Prepare(
      "INSERT INTO scans (stamp_unix_ns, source, points, grid_rows, grid_cols, azimuth_min_rad, "
      "elevation_min_rad, azimuth_step_rad, elevation_step_rad, acquisition_duration_s, "
      "t_map_scanner_true, t_map_scanner_estimated, archived_unix_ns, origin, rover_scan_id, "
      "points_crc32, mission_id, request_id) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return Prefixed(path(), insert.error());
  Statement& s = *insert;
  TM_RETURN_IF_ERROR(s.BindInt64(1, ToUnixNanos(scan.stamp)));
  TM_RETURN_IF_ERROR(s.BindText(2, scan.source));
  TM_RETURN_IF_ERROR(s.BindInt64(3, static_cast<int64_t>(scan.size())));
  TM_RETURN_IF_ERROR(s.BindInt64(4, scan.grid.rows));
  TM_RETURN_IF_ERROR(s.BindInt64(5, scan.grid.cols));
  TM_RETURN_IF_ERROR(s.BindDouble(6, scan.grid.azimuth_min_rad));
  TM_RETURN_IF_ERROR(s.BindDouble(7, scan.grid.elevation_min_rad));
  TM_RETURN_IF_ERROR(s.BindDouble(8, scan.grid.azimuth_step_rad));
  TM_RETURN_IF_ERROR(s.BindDouble(9, scan.grid.elevation_step_rad));
  TM_RETURN_IF_ERROR(s.BindDouble(10, scan.acquisition_duration_s));
  if (scan.T_map_scanner_true) {
    TM_RETURN_IF_ERROR(s.BindBlob(11, PoseBytes(*scan.T_map_scanner_true)));
  } else {
    TM_RETURN_IF_ERROR(s.BindNull(11));
  }
  TM_RETURN_IF_ERROR(s.BindBlob(12, PoseBytes(scan.T_map_scanner_estimated)));
  TM_RETURN_IF_ERROR(s.BindInt64(13, ToUnixNanos(Now())));
  TM_RETURN_IF_ERROR(s.BindText(14, origin.origin));
  if (origin.rover_scan_id >= 0) {
    TM_RETURN_IF_ERROR(s.BindInt64(15, origin.rover_scan_id));
  } else {
    TM_RETURN_IF_ERROR(s.BindNull(15));
  }
  TM_RETURN_IF_ERROR(s.BindInt64(16, points_crc32));
  if (origin.mission_id >= 0) {
    TM_RETURN_IF_ERROR(s.BindInt64(17, origin.mission_id));
  } else {
    TM_RETURN_IF_ERROR(s.BindNull(17));
  }
  if (!origin.request_id.empty()) {
    TM_RETURN_IF_ERROR(s.BindText(18, origin.request_id));
  } else {
    TM_RETURN_IF_ERROR(s.BindNull(18));
  }
  auto step = s.Step();
  if (!step.ok()) return Prefixed(path(), step.error());
  const int64_t id = db_.LastInsertRowId();

  const size_t n = scan.size();
  std::vector<double> xyz(3 * n);
  std::vector<int32_t> row_col(2 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) xyz[3 * i + static_cast<size_t>(k)] = scan.points_scanner[i][k];
    row_col[2 * i] = scan.row[i];
    row_col[2 * i + 1] = scan.col[i];
  }
  auto points = db_.Prepare(
      "INSERT INTO scan_points (scan_id, xyz_m, row_col, intensity, time_offset_s) "
      "VALUES (?, ?, ?, ?, ?)");
  if (!points.ok()) return Prefixed(path(), points.error());
  TM_RETURN_IF_ERROR(points->BindInt64(1, id));
  TM_RETURN_IF_ERROR(points->BindBlob(2, ToBytes(xyz.data(), xyz.size())));
  TM_RETURN_IF_ERROR(points->BindBlob(3, ToBytes(row_col.data(), row_col.size())));
  if (scan.has_intensity()) {
    TM_RETURN_IF_ERROR(points->BindBlob(4, ToBytes(scan.intensity.data(), n)));
  } else {
    TM_RETURN_IF_ERROR(points->BindNull(4));
  }
  if (scan.has_time()) {
    TM_RETURN_IF_ERROR(points->BindBlob(5, ToBytes(scan.time_offset_s.data(), n)));
  } else {
    TM_RETURN_IF_ERROR(points->BindNull(5));
  }
  auto step2 = points->Step();
  if (!step2.ok()) return Prefixed(path(), step2.error());
  Status committed = tx->Commit();
  if (!committed.ok()) return Prefixed(path(), committed.error());
  return id;
}

Result<ArchivedScan> Archive::GetScan(int64_t archive_id) {
  auto s = db_.Prepare(std::string(kSelectScan) + " WHERE id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, archive_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) return NotFound("archive " + path() + ": no scan " + std::to_string(archive_id));
  auto a = RowToArchivedScan(*s);
  if (!a.ok()) return Prefixed(path(), a.error());
  return a;
}

Result<std::vector<ArchivedScan>> Archive::ListScans() {
  auto s = db_.Prepare(std::string(kSelectScan) + " ORDER BY id");
  if (!s.ok()) return Prefixed(path(), s.error());
  std::vector<ArchivedScan> out;
  for (;;) {
    auto row = s->Step();
    if (!row.ok()) return Prefixed(path(), row.error());
    if (!*row) break;
    auto a = RowToArchivedScan(*s);
    if (!a.ok()) return Prefixed(path(), a.error());
    out.push_back(std::move(*a));
  }
  return out;
}

Result<std::vector<ArchivedScan>> Archive::ListScans(int64_t mission_id) {
  auto s = db_.Prepare(std::string(kSelectScan) + " WHERE mission_id = ? ORDER BY id");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  std::vector<ArchivedScan> out;
  for (;;) {
    auto row = s->Step();
    if (!row.ok()) return Prefixed(path(), row.error());
    if (!*row) break;
    auto a = RowToArchivedScan(*s);
    if (!a.ok()) return Prefixed(path(), a.error());
    out.push_back(std::move(*a));
  }
  return out;
}

Result<int64_t> Archive::ScanCount() {
  auto n = db_.QueryInt("SELECT COUNT(*) FROM scans");
  if (!n.ok()) return Prefixed(path(), n.error());
  return n;
}

Result<Scan> Archive::LoadScan(int64_t archive_id) {
  auto meta = GetScan(archive_id);
  if (!meta.ok()) return meta.error();
  const ScanStats& st = meta->stats;
  Scan scan;
  scan.id = archive_id;
  scan.stamp = st.stamp;
  scan.grid = st.grid;
  scan.T_map_scanner_true = st.T_map_scanner_true;
  scan.T_map_scanner_estimated = st.T_map_scanner_estimated;
  scan.acquisition_duration_s = st.acquisition_duration_s;
  scan.source = st.source;

  auto s = db_.Prepare(
      "SELECT xyz_m, row_col, intensity, time_offset_s FROM scan_points WHERE scan_id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, archive_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  const std::string what = "archive " + path() + ": scan " + std::to_string(archive_id);
  if (!*row) return DataLoss(what + ": metadata without points");
  const auto n = static_cast<size_t>(st.points);
  const auto xyz = s->ColumnBlob(0);
  const auto row_col = s->ColumnBlob(1);
  if (xyz.size() != n * 3 * sizeof(double)) {
    return DataLoss(what + ": xyz_m has " + std::to_string(xyz.size()) + " bytes for " +
                    std::to_string(n) + " points");
  }
  if (row_col.size() != n * 2 * sizeof(int32_t)) {
    return DataLoss(what + ": row_col has " + std::to_string(row_col.size()) + " bytes for " +
                    std::to_string(n) + " points");
  }
  scan.points_scanner.resize(n);
  scan.row.resize(n);
  scan.col.resize(n);
  for (size_t i = 0; i < n; ++i) {
    double p[3];
    std::memcpy(p, xyz.data() + i * 3 * sizeof(double), sizeof(p));
    scan.points_scanner[i] = Eigen::Vector3d(p[0], p[1], p[2]);
    int32_t rc[2];
    std::memcpy(rc, row_col.data() + i * 2 * sizeof(int32_t), sizeof(rc));
    scan.row[i] = rc[0];
    scan.col[i] = rc[1];
  }
  if (!s->ColumnIsNull(2)) {
    const auto b = s->ColumnBlob(2);
    if (b.size() != n * sizeof(float)) {
      return DataLoss(what + ": intensity has " + std::to_string(b.size()) + " bytes");
    }
    scan.intensity.resize(n);
    if (n > 0) std::memcpy(scan.intensity.data(), b.data(), b.size());
  }
  if (!s->ColumnIsNull(3)) {
    const auto b = s->ColumnBlob(3);
    if (b.size() != n * sizeof(double)) {
      return DataLoss(what + ": time_offset_s has " + std::to_string(b.size()) + " bytes");
    }
    scan.time_offset_s.resize(n);
    if (n > 0) std::memcpy(scan.time_offset_s.data(), b.data(), b.size());
  }
  if (Status v = scan.Validate(); !v.ok()) return DataLoss(what + ": " + v.error().message);
  return scan;
}

Status Archive::IntegrityCheck() {
  auto check = db_.QueryTexts("PRAGMA integrity_check");
  if (!check.ok()) return Prefixed(path(), check.error());
  if (check->empty() || check->front() != "ok") {
    return DataLoss("archive " + path() + ": integrity_check: " +
                    (check->empty() ? std::string("no answer") : check->front()));
  }
  return Status::Ok();
}

}  // namespace terramesh::db
