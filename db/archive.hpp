// The ground archive: one SQLite file of scans, meshes, maps, plans, approvals, executions,
// telemetry, events and notes, grouped by mission (docs/archive.md). Versioned schema with
// migrations (an archive written by an older build opens and is migrated forward), WAL,
// created readable by its owner only (0600: it holds request ids and the audit trail),
// foreign keys on, every write in a transaction: a row is stored whole or not at all, and a
// write that returned survives a crash (synchronous = FULL). Scans and meshes come back
// identical, bit for bit. A non-empty request id makes an insert idempotent (records.hpp).
// One Archive object is used from one thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"
#include "common/core/scan.hpp"
#include "common/core/scan_stats.hpp"
#include "common/core/time.hpp"
#include "db/records.hpp"
#include "db/sqlite.hpp"

namespace terramesh::db {

// The schema version this build writes (docs/archive.md lists every version).
inline constexpr int kArchiveSchemaVersion = 5;
// PRAGMA application_id of a Terramesh archive: 'TMAR'.
inline constexpr int32_t kArchiveApplicationId = 0x544D4152;

struct ArchiveOptions {
  bool create_if_missing = true;  // else a missing file is NotFound
  bool read_only = false;         // read-only cannot migrate: an older archive is refused
  // Migrate up to this version only (tests build archives of older versions with it).
  int target_schema_version = kArchiveSchemaVersion;
  bool quick_check = true;  // PRAGMA quick_check on open: a damaged file is refused at once
};

// Where an archived scan came from.
struct ScanOrigin {
  std::string origin;          // the rover server's address, or "offline"
  int64_t rover_scan_id = -1;  // the scan's id on the rover (-1: none)
  int64_t mission_id = -1;     // the mission it was taken for (-1: none)
  std::string request_id;      // idempotency key ("" : none)
};

// One row of the scans table: ids, provenance and the scan's stats (stats.scan_id is the
// archive id).
struct ArchivedScan {
  int64_t archive_id = -1;
  ScanOrigin origin;
  Time archived_at{};
  ScanStats stats;
};

struct ArchiveDigestPart {
  std::string name;  // "scans", "meshes", "plans", "approvals", "executions", "telemetry", ...
  int64_t rows = 0;
  std::string sha256;
};
struct ArchiveDigest {
  std::string sha256;  // over the parts
  std::vector<ArchiveDigestPart> parts;
};

class Archive {
 public:
  // Opens or creates the archive at `path` (":memory:" for an in-memory one). Refuses a file
  // that is not SQLite, a SQLite file of another application, a damaged archive, or one whose
  // schema is newer than this build's, with a message naming the file and the reason.
  static Result<Archive> Open(const std::string& path, const ArchiveOptions& options = {});

  Archive(Archive&&) noexcept = default;
  Archive& operator=(Archive&&) noexcept = default;

  const std::string& path() const { return db_.path(); }
  int schema_version() const { return schema_version_; }
  // The version the file had before Open migrated it (0 for a new archive).
  int opened_at_version() const { return opened_at_version_; }
  bool read_only() const { return read_only_; }

  // Stores the scan (metadata and points) in one transaction; returns its archive id.
  // The archive computes the points' CRC-32 itself (ScanPointsCrc32) and stores it; a nonzero
  // `expected_crc32` (what the rover reported) that differs is DataLoss: the points changed on
  // the way. Refuses a scan that fails Scan::Validate.
  Result<int64_t> AddScan(const Scan& scan, const ScanOrigin& origin, uint32_t expected_crc32 = 0);
  // The scan with its points; NotFound for an unknown id, DataLoss for inconsistent blobs.
  Result<Scan> LoadScan(int64_t archive_id);
  Result<ArchivedScan> GetScan(int64_t archive_id);
  // Every scan, oldest archive id first.
  Result<std::vector<ArchivedScan>> ListScans();
  Result<int64_t> ScanCount();
  // The scans of a mission, oldest first.
  Result<std::vector<ArchivedScan>> ListScans(int64_t mission_id);
  // The archive id of the row with this request id in `table` (scans, meshes, maps, plans,
  // approvals, executions, events), or -1.
  Result<int64_t> FindByRequestId(std::string_view table, std::string_view request_id);

  // Missions (records.hpp). AddMission stores the goals with it.
  Result<int64_t> AddMission(const MissionRecord& mission);
  Result<MissionRecord> GetMission(int64_t mission_id);
  Result<std::vector<MissionRecord>> ListMissions();
  // The newest mission still kRunning whose file_hash matches (for resuming), or NotFound.
  Result<MissionRecord> FindRunningMission(std::string_view file_hash);
  Status MarkGoalReached(int64_t mission_id, int32_t goal_index, Time at);
  Status EndMission(int64_t mission_id, MissionStatus status, std::string_view outcome, Time at);

  Result<int64_t> AddMesh(const MeshRecord& mesh);
  Result<MeshRecord> LoadMesh(int64_t mesh_id);
  // Without the mesh's vertices and faces (mesh stays empty; counts in the return).
  struct MeshInfo {
    MeshRecord record;
    int64_t vertices = 0;
    int64_t faces = 0;
  };
  Result<std::vector<MeshInfo>> ListMeshes(int64_t mission_id = -1);

  Result<int64_t> AddMap(const MapRecord& map);
  Result<MapRecord> GetMap(int64_t map_id);
  // The newest map of a mission, or NotFound.
  Result<MapRecord> LatestMap(int64_t mission_id);

  Result<int64_t> AddPlan(const PlanRecord& plan);
  Result<PlanRecord> GetPlan(int64_t plan_id);
  // The plans of a mission with their segments, oldest first (-1: every plan).
  Result<std::vector<PlanRecord>> ListPlans(int64_t mission_id = -1);

  // The segment (plan_id, segment_index) must exist (foreign key; kFailedPrecondition if not).
  Result<int64_t> AddApproval(const ApprovalRecord& approval);
  Result<std::vector<ApprovalRecord>> ListApprovals(int64_t plan_id);

  Result<int64_t> AddExecution(const ExecutionRecord& execution);
  // Sets ended_at, outcome, distance, end poses and message of a started execution.
  Status FinishExecution(const ExecutionRecord& execution);
  Result<std::vector<ExecutionRecord>> ListExecutions(int64_t mission_id);

  // One transaction for the whole batch (one prepared statement, rebound per row). Samples whose
  // (mission, rover_session, stamp) is already stored are skipped and counted.
  Result<TelemetryInsert> AddTelemetry(int64_t mission_id,
                                       const std::vector<TelemetrySample>& samples);
  // Samples with from <= stamp <= to, by rover session, then oldest first.
  Result<std::vector<TelemetrySample>> TelemetryBetween(int64_t mission_id, Time from, Time to);
  Result<int64_t> TelemetryCount(int64_t mission_id);

  Result<int64_t> AddEvent(const EventRecord& event);
  // Many events in one transaction (request ids deduplicated as in AddEvent); returns how many
  // were new.
  Result<int64_t> AddEvents(const std::vector<EventRecord>& events);
  Result<std::vector<EventRecord>> ListEvents(int64_t mission_id);
  // Audit records in one transaction; a record already stored (same origin, rover sequence and
  // time) is skipped. Returns how many were new.
  Result<int64_t> AddAudit(const std::vector<AuditRecord>& records);
  // Every audit record (mission_id -1) or a mission's, in the rover's order.
  Result<std::vector<AuditRecord>> ListAudit(int64_t mission_id = -1);
  Result<int64_t> AddNote(const NoteRecord& note);
  Result<std::vector<NoteRecord>> ListNotes(int64_t mission_id);

  // A robot's log imported from a bag (imported_log.cpp): a new mission of kind kImported (status
  // goal_reached: schema 3's CHECK admits no other ended state; the kind says what it is) with its
  // topics, its decoded streams and its clouds, in one transaction. Doubles come back bit for bit.
  Result<int64_t> AddImportedLog(const ImportedLogInfo& info, const RobotLog& log);
  Result<ImportedLogInfo> GetImportedLogInfo(int64_t mission_id);
  // The log as imported; clouds only when with_clouds.
  Result<RobotLog> LoadImportedLog(int64_t mission_id, bool with_clouds = true);

  // The driven segments (as planned), the driven path and the scan positions of a mission.
  Result<TraversePath> PlannedVersusDriven(int64_t mission_id);

  // A SHA-256 of what the mission's run produced (docs/archive.md, "Digest"): scans and their
  // points, meshes, maps, plans, approvals, executions, telemetry and the rover's events, without
  // wall-clock stamps, compute times, request ids, addresses or the audit. Two runs of the same
  // mission on a lockstep rover give the same digest; the parts say where two runs differ.
  Result<ArchiveDigest> ContentDigest(int64_t mission_id);

  // PRAGMA integrity_check: ok, or DataLoss with SQLite's first complaint.
  Status IntegrityCheck();

  // For modules that add tables through a migration of their own.
  Database& database() { return db_; }

 private:
  explicit Archive(Database db) : db_(std::move(db)) {}
  Status Initialise(const ArchiveOptions& options, bool existed);
  Status WritableCurrent(std::string_view what) const;
  Status Migrate(int from, int to);

  Database db_;
  bool read_only_ = false;
  int schema_version_ = 0;
  int opened_at_version_ = 0;
};

// The SQL of migration `version` (1..kArchiveSchemaVersion): version 1 creates the schema,
// later ones alter it. Exposed for docs/archive.md and the migration tests.
std::string_view MigrationSql(int version);

}  // namespace terramesh::db
