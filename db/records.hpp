// The rows of the ground archive beyond scans (docs/archive.md, schema version 3): missions and
// their goals, meshes, maps (scan transforms), plans with their segments and cost profiles,
// approvals and rejections, segment executions, telemetry, events and operator notes. Plain
// values of core types: the archive knows no proto, no gRPC, no planner.
//
// Ids: `id` is the archive's row id (-1 until stored); rover_* ids are the rover's own. A
// non-empty `request_id` makes an insert idempotent: a second insert with the same request id
// stores nothing and returns the first row's id (a retried or resumed mission duplicates nothing).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/core/time.hpp"
#include "common/core/triangle_mesh.hpp"

namespace terramesh::db {

enum class MissionStatus { kRunning, kGoalReached, kFailed, kAborted };
std::string_view ToString(MissionStatus status);
Result<MissionStatus> MissionStatusFromString(std::string_view text);

// What a mission row is: a traverse the mission runner drove, or a robot's log imported from a bag.
enum class MissionKind { kTraverse, kImported };
std::string_view ToString(MissionKind kind);

// The provenance of an imported log (imported_logs table).
struct ImportedLogInfo {
  int64_t mission_id = -1;
  std::string name;    // the mission's name
  std::string source;  // the bag's file name
  std::string format;  // "ros1" or "ros2"
  int64_t source_bytes = 0;
  std::string robot_name;
  std::string robot_file;  // the robot file's text as imported
  Time imported_at{};
};

struct MissionGoal {
  int32_t index = 0;  // 0, 1, ... in the order they are driven to
  double x_m = 0.0, y_m = 0.0;
  double tolerance_m = 1.0;
  std::optional<Time> reached_at;  // set when the rover got within tolerance_m
};

struct MissionRecord {
  int64_t id = -1;
  std::string name;
  std::string mission_file;  // the mission file's text as it was run
  std::string file_hash;     // a hash of mission_file: a resumed run finds its mission by it
  // Unique beyond this archive (random, chosen when the mission starts): the prefix of every
  // request id the mission sends, so two archives never send a rover the same id.
  std::string uid;
  std::string server;  // the rover server's address
  Time started_at{};
  std::optional<Time> ended_at;
  MissionStatus status = MissionStatus::kRunning;
  std::string outcome;  // why it ended ("goal reached", "segment limit 12 reached", ...)
  std::vector<MissionGoal> goals;
  MissionKind kind = MissionKind::kTraverse;
};

// A terrain mesh as received from the rover (vertices in the frame `frame`, placed in the map by
// T_map_mesh). Stored bit for bit, like scans.
struct MeshRecord {
  int64_t id = -1;
  int64_t mission_id = -1;     // -1: none
  int64_t scan_id = -1;        // archive id of the scan it was built from (-1: none)
  int64_t rover_mesh_id = -1;  // the mesh's id on the rover (-1: none)
  std::string request_id;
  Time created_at{};
  std::string frame = "map";  // "map" or "scanner"
  Pose3 T_map_mesh = Pose3::Identity();
  TriangleMesh mesh;
  double compute_s = 0.0;  // rover wall time spent building it
};

// A map version: the set of scans and their transforms into the map frame (seed §3, the map as
// scan meshes linked by rigid transforms).
struct MapScan {
  int64_t scan_id = -1;  // archive id
  Pose3 T_map_scanner = Pose3::Identity();
};

struct MapRecord {
  int64_t id = -1;
  int64_t mission_id = -1;
  int64_t rover_map_version = -1;
  std::string request_id;
  Time created_at{};
  std::vector<MapScan> scans;
};

// One 20-30 m piece of a plan (seed §4): its waypoints in the map frame, what the planner says of
// it, and the hash an approval is pinned to.
struct PlanSegment {
  int32_t index = 0;
  std::vector<Eigen::Vector3d> waypoints_map;  // m
  double length_m = 0.0;
  double max_slope_rad = 0.0;
  double cost = 0.0;
  std::string segment_hash;
};

// A cost profile: the cost function's name and its parameters (name -> value, units in names).
struct CostParameter {
  std::string name;
  double value = 0.0;
  friend bool operator==(const CostParameter&, const CostParameter&) = default;
};

struct PlanRecord {
  int64_t id = -1;
  int64_t mission_id = -1;
  int64_t rover_plan_id = -1;
  std::string request_id;
  Time created_at{};
  std::string cost_function;
  std::vector<CostParameter> cost_parameters;
  Eigen::Vector3d start_map = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_map = Eigen::Vector3d::Zero();
  double length_m = 0.0;
  double cost = 0.0;
  int64_t map_version = -1;
  std::vector<PlanSegment> segments;
};

enum class Decision { kApproved, kRejected };
std::string_view ToString(Decision decision);

struct ApprovalRecord {
  int64_t id = -1;
  int64_t plan_id = -1;  // archive ids: the segment (plan_id, segment_index) must exist
  int32_t segment_index = 0;
  Decision decision = Decision::kApproved;
  std::string operator_name;
  std::string policy;  // "auto", "ask" (a human typed it), "reject"
  Time decided_at{};
  std::string segment_hash;  // the hash of the segment as the operator saw it
  std::string reason;
  std::string request_id;
};

// One drive of an approved segment.
struct ExecutionRecord {
  int64_t id = -1;
  int64_t plan_id = -1;
  int32_t segment_index = 0;
  std::string request_id;
  Time started_at{};
  std::optional<Time> ended_at;
  // The API's ExecutionOutcome in lower case ("reached", "emergency_stop", "cancelled", ...),
  // "interrupted" (the server restarted), "failed" (the call failed), "" while running.
  std::string outcome;
  double distance_m = 0.0;
  std::optional<Pose3> T_map_base_estimated_end;
  std::optional<Pose3> T_map_base_true_end;
  std::string message;
};

// One telemetry sample of the rover. (mission_id, rover_session, stamp) is unique: a sample
// received twice is stored once. The rover's clock restarts with the rover server (a simulated
// run starts at the epoch), so samples of different server runs ("sessions") are told apart by
// rover_session, which the mission runner counts.
struct TelemetrySample {
  int32_t rover_session = 0;
  Time stamp{};
  std::string state;  // the rover's state machine state ("DRIVING", ...)
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;  // simulator truth
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
  double cross_track_error_m = 0.0;
  double heading_error_rad = 0.0;
  double position_sigma_m = 0.0;  // sqrt of the trace of the position covariance
};

struct TelemetryInsert {
  int64_t inserted = 0;
  int64_t duplicates = 0;  // samples already stored (same mission, session and stamp)
};

struct EventRecord {
  int64_t id = -1;
  int64_t mission_id = -1;
  Time stamp{};
  std::string kind;  // "scan", "mesh", "plan", "approval", "execution", "link", "resume", ...
  std::string message;
  std::string request_id;
};

// One record of a rover's audit trail, copied from Rover.ListAudit (docs/api.md, "Audit").
struct AuditRecord {
  int64_t id = -1;
  int64_t mission_id = -1;  // the mission that copied it (-1: none)
  std::string origin;       // the rover's address
  int64_t rover_sequence = 0;
  Time rover_stamp{};     // rover time of the decision
  int64_t unix_ns = 0;    // wall clock of the decision (on the rover)
  std::string principal;  // empty: the caller was not authenticated
  std::string role, auth_method, peer, method, request_id, request_sha256, code, message;
};

struct NoteRecord {
  int64_t id = -1;
  int64_t mission_id = -1;
  Time stamp{};
  std::string author;
  std::string text;
};

// A traverse as the operator looks at it: the segments that were driven, as planned, and the path
// the rover reported while driving them.
struct TraversePath {
  struct DrivenSegment {
    int64_t plan_id = -1;
    PlanSegment planned;
    ExecutionRecord execution;
  };
  std::vector<DrivenSegment> segments;            // in execution order
  std::vector<Eigen::Vector3d> driven_estimated;  // telemetry, oldest first
  std::vector<Eigen::Vector3d> driven_true;       // where the truth is known
  std::vector<Eigen::Vector3d> scan_positions;    // scanner positions (estimated) of the mission
};

}  // namespace terramesh::db
