// What the rover reports to the ground, as plain values (no gRPC): the types the RoverLink
// returns and the headless commands and the console show.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/core/pose.hpp"
#include "common/core/scan.hpp"
#include "common/core/scan_stats.hpp"
#include "common/core/time.hpp"
#include "common/core/triangle_mesh.hpp"

namespace terramesh::ground {

// One progress event of a long rover operation.
struct ProgressEvent {
  double fraction = 0.0;  // in [0, 1]
  std::string stage;      // "scanning", "fetching", ...
  double elapsed_s = 0.0;
};

// The rover's answer to AcquireScan: the kept scan's stats (scan_id = its id on the rover).
struct AcquireReport {
  ScanStats stats;
  uint64_t noise_seed = 0;
  Pose3 T_map_base_true = Pose3::Identity();
  double compute_s = 0.0;  // rover wall time
};

// A scan fetched with GetScan, verified against its CRC-32.
struct FetchedScan {
  Scan scan;
  ScanStats stats;  // as announced by the rover
  int32_t chunks = 0;
};

// The rover's state machine (docs/api.md, "State machine").
enum class RoverState {
  kUnknown,
  kIdle,
  kScanning,
  kMapping,
  kLocalizing,
  kPlanning,
  kAwaitingApproval,
  kDriving,
  kEStopped,
  kFault,
};
// "IDLE", "SCANNING", ... as the API names them (without the ROVER_STATE_ prefix).
std::string_view ToString(RoverState state);

// The motion lease as its holder keeps it (the id is secret to the holder).
struct LeaseToken {
  std::string lease_id;
  uint64_t epoch = 0;
  double timeout_s = 0.0;  // wall seconds without a renewal after which it is lost
};

struct RoverEventReport {
  Time stamp{};  // rover time
  std::string kind;
  std::string message;
  int64_t sequence = 0;  // 1, 2, ... per rover lifetime
};

struct RoverStatusReport {
  RoverState state = RoverState::kUnknown;
  std::string state_reason;
  Time stamp{};  // rover time
  bool estop_latched = false;
  std::string estop_by, estop_reason;
  bool lease_held = false;
  std::string lease_holder;
  uint64_t lease_epoch = 0;
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;  // simulator truth
  double position_sigma_m = 0.0;         // sqrt of the trace of the position covariance
  bool lost = false;
  int64_t map_version = 0;
  int64_t current_plan_id = 0;
  int32_t executing_segment = -1;
  std::string fault;
  int64_t scans = 0;
  double time_scale = 1.0;
  double odometer_m = 0.0;
  // Who the rover says is asking, and whether the link is authenticated end to end (mTLS).
  std::string caller_name;
  std::string caller_role;  // "observer", "operator", "supervisor"
  std::string caller_auth;  // "certificate", "token", "insecure"
  bool transport_secure = false;
  bool lockstep = false;  // rover time runs on the lockstep clock
  int64_t estop_count = 0;
  int64_t audit_last_sequence = 0;
};

// One record of the rover's audit trail (Rover.ListAudit).
struct AuditEntry {
  int64_t sequence = 0;
  Time stamp{};                              // rover time
  int64_t unix_ns = 0;                       // wall clock
  std::string principal, role, auth_method;  // empty principal: not authenticated
  std::string peer, method, request_id, request_sha256, code, message;
};

struct AuditPageReport {
  std::vector<AuditEntry> records;  // oldest first
  int64_t first_kept_sequence = 0;
  int64_t last_sequence = 0;
};

struct TelemetryReport {
  int64_t sequence = 0;
  Time stamp{};  // rover time
  RoverState state = RoverState::kUnknown;
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;
  double position_sigma_m = 0.0;
  double v_measured_mps = 0.0;
  double omega_measured_radps = 0.0;
  double cross_track_m = 0.0;
  double alpha_rad = 0.0;  // the controller's heading error to its goal (Astolfi's alpha)
  int64_t plan_id = 0;
  int32_t segment_index = -1;
  int64_t dropped = 0;
  std::vector<RoverEventReport> events;
};

// BuildMesh's result: the kept mesh's stats and the pipeline's counts (seed §2).
struct MeshBuildReport {
  int64_t scan_id = 0;
  int64_t vertices = 0, faces = 0;
  std::string frame;  // "scanner"
  Pose3 T_map_mesh = Pose3::Identity();
  uint32_t crc32 = 0;
  int64_t points = 0, delaunay_triangles = 0, removed_cv = 0, removed_perimeter = 0;
  int64_t decimated_triangles = 0;
  double total_s = 0.0;  // rover wall time
};

// A mesh fetched with GetMesh, verified against its CRC-32.
struct FetchedMesh {
  TriangleMesh mesh;
  std::string frame;  // "scanner" (a scan mesh) or "map" (the composite)
  Pose3 T_map_mesh = Pose3::Identity();
  int64_t map_version = 0;
  int32_t chunks = 0;
};

struct LocalizeReport {
  Pose3 T_map_scanner = Pose3::Identity();
  Pose3 T_map_base = Pose3::Identity();  // after the correction
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();
  double correction_yaw_rad = 0.0;
  bool converged = false, healthy = false, applied = false, map_updated = false, anchored = false;
  std::string health;
  double rms_m = 0.0, inlier_ratio = 0.0;
  int64_t map_version = 0;
  double compute_s = 0.0;
  bool has_true_pose = false;
  double position_error_m = 0.0, yaw_error_rad = 0.0;
};

struct MapReport {
  struct Entry {
    int64_t scan_id = 0;  // the rover's
    Pose3 T_map_scanner = Pose3::Identity();
    int64_t faces = 0;
  };
  int64_t map_version = 0;
  std::vector<Entry> scans;
  int64_t composite_faces = 0;
};

struct CostFunctionInfo {
  struct Parameter {
    std::string name, unit;
    double default_value = 0.0, min_value = 0.0, max_value = 0.0;
    std::string description;
  };
  std::string name, description;
  std::vector<Parameter> parameters;
};

struct PlanRequest {
  std::string request_id;
  LeaseToken lease;
  bool two_person_rule = false;
  double goal_x_m = 0.0, goal_y_m = 0.0;
  std::string cost_function;
  std::vector<std::pair<std::string, double>> parameters;
  double segment_min_length_m = 20.0, segment_max_length_m = 30.0;
};

struct SegmentReport {
  int32_t index = 0;
  std::vector<Eigen::Vector3d> waypoints_map;
  double length_m = 0.0, cost = 0.0, max_slope_rad = 0.0;
  uint64_t hash = 0;
  Eigen::Vector3d start_pose = Eigen::Vector3d::Zero();  // x_m, y_m, yaw_rad
  Eigen::Vector3d end_pose = Eigen::Vector3d::Zero();
  std::string status;      // "planned", "approved", "rejected", "executing", "done", "stopped"
  std::string decided_by;  // who approved or rejected it (the rover's record)
  std::string rejection_reason;  // for a rejection
};

struct PlanReport {
  int64_t plan_id = 0;
  int64_t map_version = 0;
  std::string cost_profile;  // "NAME:k=v,..."
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> waypoints_map;
  std::vector<SegmentReport> segments;
  double length_m = 0.0, cost = 0.0, max_slope_rad = 0.0;
  int64_t nodes_expanded = 0;
  double compute_s = 0.0;
  std::string planned_by;        // the principal who planned it
  bool two_person_rule = false;  // its segments need an approver other than planned_by
};

struct ApprovalReport {
  std::string operator_name;
  Time decided_at{};  // wall clock
  Time expires_at{};
  uint64_t segment_hash = 0;
  std::string rejection_reason;
};

struct ExecutionProgressReport {
  Time stamp{};  // rover time
  double progress_m = 0.0, length_m = 0.0, cross_track_m = 0.0;
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;
  double v_commanded_mps = 0.0;
  bool final_approach = false;
};

struct ExecutionReport {
  std::string outcome;  // "reached", "emergency_stop", "cancelled", ... (lower case of the API's)
  bool reached = false;
  std::string message;
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;
  double end_error_estimated_m = 0.0, end_error_true_m = 0.0;
  double distance_m = 0.0, duration_s = 0.0, wall_s = 0.0, max_cross_track_m = 0.0;
};

}  // namespace terramesh::ground
