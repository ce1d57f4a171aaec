// The rover core behind the gRPC handlers (docs/api.md): its state machine, lease, E-stop,
// LIDAR and kept scans, meshes, map, localisation, plans and approvals, the control loop that
// executes segments, events and the telemetry fan-out. Plain C++ (no gRPC): the services only
// convert and call it. Thread-safe: handlers on gRPC's threads call it concurrently; the state
// machine lets one activity (scan, mesh, localise, plan, drive) run at a time.
//
// A rover built from a LIDAR alone (the first constructor) scans from a fixed pose and has no
// motion: localisation, planning and execution are refused with FailedPrecondition.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/api/identity.hpp"
#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/core/scan.hpp"
#include "common/core/scan_stats.hpp"
#include "common/core/triangle_mesh.hpp"
#include "common/localization/fix_gate.hpp"
#include "common/localization/health_policy.hpp"
#include "common/localization/localizer.hpp"
#include "common/planning/cost_function.hpp"
#include "common/planning/search.hpp"
#include "common/terrain/pipeline.hpp"
#include "rover_server/core/audit_log.hpp"
#include "rover_server/core/clock.hpp"
#include "rover_server/core/control_loop.hpp"
#include "rover_server/core/lease.hpp"
#include "rover_server/core/plan_book.hpp"
#include "rover_server/core/request_log.hpp"
#include "rover_server/core/rover_map.hpp"
#include "rover_server/core/state_machine.hpp"
#include "rover_server/core/telemetry_hub.hpp"
#include "rover_server/drivers/lidar_driver.hpp"
#include "rover_server/drivers/sensors.hpp"

namespace terramesh::rover {

// A kept scan: the points and its stats (with the API's CRC-32).
struct KeptScan {
  std::shared_ptr<const Scan> scan;
  ScanStats stats;
  uint64_t noise_seed = 0;
  Pose3 T_map_base = Pose3::Identity();  // the rover body when it took the scan (truth in sim)
  double compute_s = 0.0;                // wall time spent computing it
  Pose3 T_map_base_estimated = Pose3::Identity();  // the rover's estimate then
  double odometer_m = 0.0;                         // distance driven when it was taken
  size_t bytes = 0;                                // its share of the store's budget
};

// A scan's mesh (BuildMesh), in the scanner frame.
struct KeptMesh {
  int64_t scan_id = 0;
  std::shared_ptr<const TriangleMesh> mesh;      // the result (decimated unless asked not to)
  std::shared_ptr<const TriangleMesh> map_mesh;  // full resolution, filtered: what joins the map
  int64_t points = 0, delaunay_triangles = 0, removed_cv = 0, removed_perimeter = 0;
  int64_t filtered_triangles = 0, decimated_triangles = 0;
  double cv_threshold_pct = 0.0, max_perimeter_m = 0.0;
  terrain::StageTimes times;
  size_t bytes = 0;  // its share of the store's budget
};

struct BuildMeshOptions {
  double cv_threshold_pct = 0.0;  // 0: the pipeline's default for the scan's step
  double max_perimeter_m = 0.0;   // 0: the pipeline's default
  bool skip_decimation = false;
};

struct LocalizeOptions {
  bool dry_run = false;
  bool skip_map_update = false;
};

struct LocalizeOutcome {
  Pose3 T_map_scanner = Pose3::Identity();
  Pose3 T_map_scanner_odometry = Pose3::Identity();
  Pose3 T_map_base = Pose3::Identity();  // after the correction
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();
  double correction_yaw_rad = 0.0;
  bool icp_converged = false;
  int32_t icp_iterations = 0;
  int64_t icp_inliers = 0;
  double icp_inlier_ratio = 0.0, icp_rms_m = 0.0;
  bool healthy = false;
  std::string health;
  bool applied = false, map_updated = false, anchored = false;
  int64_t map_version = 0;
  int64_t submap_points = 0;
  std::vector<int64_t> scans_seen;
  double verified_fraction = 0.0;
  double compute_s = 0.0;
  bool has_true_pose = false;
  double position_error_m = 0.0, yaw_error_rad = 0.0;
  // Localize: the fix gate's verdict (empty for an anchor scan and GlobalLocalize).
  std::optional<localization::FixVerdict> verdict;
};

struct PoseReport {
  double t_s = 0.0;
  Pose3 T_map_base = Pose3::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::optional<Pose3> T_map_base_true;
  bool lost = false;
  std::string source;
  double distance_since_fix_m = 0.0;
};

struct PlanOptions {
  double goal_x_m = 0.0, goal_y_m = 0.0;
  std::optional<double> goal_z_m;
  std::string cost_function;
  std::map<std::string, double> parameters;
  planning::SearchAlgorithm algorithm = planning::SearchAlgorithm::kBidirectionalAStar;
  bool skip_simplification = false;
  double segment_min_length_m = 0.0;  // 0: 20; else at least RoverConfig::min_segment_length_m
  double segment_max_length_m = 0.0;  // 0: 30; else at least RoverConfig::min_segment_length_m
  // The two-person rule: each segment must be approved by an operator other than the planner.
  bool two_person_rule = false;
};

struct RoverStatusReport {
  RoverState state = RoverState::kIdle;
  std::string state_reason;
  double t_s = 0.0;
  bool estop_latched = false;
  std::string estop_by, estop_reason;
  double estop_t_s = 0.0;
  LeaseStatus lease;
  PoseReport pose;
  int64_t map_version = 0;
  int64_t current_plan_id = 0;
  int32_t executing_segment = -1;
  std::vector<DriverHealth> drivers;
  std::string fault;
  int64_t scans = 0;
  double time_scale = 1.0;
  double control_period_s = 0.0;
  double odometer_m = 0.0;
  localization::LocalizationHealth localization_health;
};

struct EStopReport {
  bool was_driving = false;
  double applied_after_s = 0.0;
  double control_period_s = 0.0;
  double v_commanded_mps = 0.0;
  std::string by, reason;
  double t_s = 0.0;
};

struct RoverConfig {
  ControlConfig control;
  LeaseConfig lease;
  double start_tolerance_m = 1.0;
  terrain::TerrainMeshConfig mesh;  // map_frame is forced false: meshes stay in the scanner frame
  localization::LocalizationConfig localization = [] {
    localization::LocalizationConfig c;
    c.icp.method = registration::IcpMethod::kPointToPlane;
    return c;
  }();
  // What a scan registers against (docs/api.md, "Localisation"): the a-priori DEM alone
  // (absolute, everywhere, errors that do not accumulate), the composite (scan meshes over the
  // DEM), or the scan meshes alone (the paper's scan map; empty until the first scan anchors it).
  enum class LocalizeTarget { kPrior, kComposite, kScans };
  LocalizeTarget localize_against = LocalizeTarget::kPrior;
  // Whether a scan-to-map registration is applied, and the degeneracy-aware fix it applies
  // (common/localization/fix_gate.hpp; docs/localization.md).
  localization::FixGateConfig fix_gate;
  // Localisation health the rover acts on: approval of new segments is refused while the
  // localisation is older than max_distance_since_fix_m of driving, or while the last fix's weakest
  // direction has a sigma above these (docs/api.md, "Localisation health").
  localization::HealthPolicyConfig health_policy;
  // GlobalLocalize's fix: the estimate's sigmas after it.
  double fix_position_sigma_m = 0.05;
  double fix_yaw_sigma_rad = DegToRad(0.5);
  size_t events_kept = 1000;
  // Bounds on what a call may cost (docs/api.md, "Bounds").
  double min_segment_length_m = 1.0;  // an explicit segment length below this is refused
  size_t max_plan_segments = 500;     // a plan that needs more is refused
  // Kept scans and meshes beyond this many bytes are evicted, oldest first (the map keeps the
  // meshes it holds; a new scan is never evicted by its own arrival).
  size_t store_max_bytes = size_t{1} << 30;
  size_t max_telemetry_streams = 64;  // more subscriptions are refused (ResourceExhausted)
  size_t audit_records_kept = 10000;  // the newest audit records the rover keeps
  // The lockstep clock (ControlConfig::lockstep): the rover time an activity takes, during which
  // the rover stands and its sensors and estimator run (a scan takes its acquisition time). The
  // defaults are about three times this project's measured compute on a 2-core machine: a flight
  // computer is slower.
  double lockstep_warmup_s = 1.0;
  double lockstep_mesh_s = 1.0;
  double lockstep_localize_s = 3.0;
  double lockstep_plan_s = 1.0;
};

// Everything a full rover is made of. The drivers, body and map are owned by the rover.
struct RoverParts {
  std::unique_ptr<LidarDriver> lidar;
  std::unique_ptr<ImuDriver> imu;
  std::unique_ptr<WheelOdometryDriver> wheels;
  std::unique_ptr<CompassDriver> compass;
  std::unique_ptr<DriveActuator> drive;
  // The simulated world the sim drivers sense (null on hardware); the loop's clock advances it.
  std::unique_ptr<SimulatedWorld> world;
  std::unique_ptr<RoverMap> map;
  Pose3 T_map_base_start = Pose3::Identity();
  uint64_t world_seed = 1;
  RoverConfig config;
  const WallClock* wall = nullptr;  // null: the system clock
};

class Rover {
 public:
  static constexpr std::chrono::milliseconds kBusyWait{1000};

  // A scan-only rover at a fixed pose (no motion, no map).
  Rover(std::unique_ptr<LidarDriver> lidar, const Pose3& T_map_base, uint64_t world_seed,
        const RoverConfig& config = {});
  // A full rover; its control loop starts at once.
  explicit Rover(RoverParts parts);
  ~Rover();

  // --- Scans (Mapping) --------------------------------------------------------------------
  // Scans from the current pose and keeps the scan. noise_seed 0 derives a seed from the world
  // seed and the scan's id. An activity still running is waited for up to kBusyWait, then
  // FailedPrecondition naming the state; the driver's error (the scan is not kept) when progress
  // returns false.
  Result<KeptScan> AcquireScan(const Lease& lease, uint64_t noise_seed,
                               const std::function<bool(double)>& progress);
  Result<KeptScan> GetScan(int64_t scan_id) const;
  std::vector<KeptScan> ListScans() const;  // oldest first

  // Meshes a kept scan (scanner frame) and keeps the mesh. `keep` is asked before the mesh is
  // kept (false: the call was cancelled or its deadline passed; Error then). `on_stage` sees each
  // pipeline stage as it ends (terrain::MeshStageCallback); returning false stops the meshing.
  Result<KeptMesh> BuildMesh(const Lease& lease, int64_t scan_id, const BuildMeshOptions& options,
                             const std::function<bool()>& keep,
                             const terrain::MeshStageCallback& on_stage = nullptr);
  Result<KeptMesh> GetMesh(int64_t scan_id) const;
  // NotFound... when this rover has no map (a scan-only rover).
  Result<std::pair<TriangleMesh, int64_t>> CompositeMesh() const;
  Result<MapSummary> Map() const;

  // --- Localisation -------------------------------------------------------------------------
  Result<LocalizeOutcome> Localize(const Lease& lease, int64_t scan_id,
                                   const LocalizeOptions& options,
                                   const std::function<bool()>& keep);
  // Applied only for a scan taken where the rover stands now (the same moved-since-scan check as
  // Localize): a fix for where the rover was is not a fix for where it is.
  Result<LocalizeOutcome> GlobalLocalize(const Lease& lease, int64_t scan_id, bool dry_run,
                                         uint64_t seed, const std::function<bool()>& keep);
  PoseReport Pose() const;

  // The stop-scan cycle where the rover stands: AcquireScan, BuildMesh, Localize (map updated).
  struct SurveyResult {
    int64_t scan_id = 0;
    int64_t mesh_faces = 0;
    LocalizeOutcome fix;
  };
  Result<SurveyResult> Survey(const Lease& lease, const std::function<bool()>& keep);

  // --- Planning -----------------------------------------------------------------------------
  Result<KeptPlan> PlanPath(const Lease& lease, const api::Principal& by,
                            const PlanOptions& options, const std::function<bool()>& keep);
  Result<KeptPlan> GetPlan(int64_t plan_id) const;

  // --- Approvals and execution (lease holder only) ------------------------------------------
  // The lease holder approves; for a plan under the two-person rule, an operator other than the
  // planner approves (with or without the lease) and the planner may not.
  Result<ApprovalRecord> ApproveSegment(const Lease& lease, const api::Principal& by,
                                        int64_t plan_id, int32_t index, uint64_t hash,
                                        double valid_for_s);
  Result<ApprovalRecord> RejectSegment(const Lease& lease, const api::Principal& by,
                                       int64_t plan_id, int32_t index, const std::string& reason);
  Result<std::shared_ptr<Execution>> ExecuteSegment(const Lease& lease, int64_t plan_id,
                                                    int32_t index, uint64_t hash);
  // Stops a running segment (anyone may). Returns the execution stopped, or null.
  std::shared_ptr<Execution> CancelExecution(const std::string& by, ExecutionOutcome outcome,
                                             const std::string& why);

  // --- Rover: lease, E-stop, status, telemetry --------------------------------------------
  // break_existing needs a supervisor: PermissionDenied otherwise.
  Result<LeaseGrant> AcquireLease(const api::Principal& by, const std::string& request_id,
                                  bool break_existing);
  Result<LeaseGrant> RenewLease(const Lease& lease);
  // Returns whether a running segment was stopped.
  Result<bool> ReturnLease(const Lease& lease);
  EStopReport EmergencyStop(const std::string& by, const std::string& reason);
  // The lease holder clears a stop it pressed itself or the rover's own; a stop pressed by
  // another principal needs a supervisor (PermissionDenied otherwise).
  Status ClearEmergencyStop(const Lease& lease, const api::Principal& by);
  // How many E-stops have been pressed (a new stop is a new thing to clear).
  int64_t estop_count() const;
  RoverStatusReport GetStatus() const;
  // The localisation health policy now (RoverConfig::health_policy).
  localization::LocalizationHealth GetLocalizationHealth() const;
  // ResourceExhausted beyond RoverConfig::max_telemetry_streams. The stream's first sample is
  // the rover now; `lossless` (the lockstep clock) makes the rover wait for the reader rather
  // than drop a sample.
  Result<std::shared_ptr<TelemetryHub::Subscription>> SubscribeTelemetry(double rate_hz,
                                                                         size_t depth,
                                                                         bool lossless = false);
  bool lockstep() const { return config_.control.lockstep; }
  std::vector<RoverEventRecord> Events() const;

  // Every incoming call: the link watchdog's keep-alive.
  void NoteClientActivity();

  RequestLog& requests() { return requests_; }
  AuditLog& audit() { return audit_; }
  const AuditLog& audit() const { return audit_; }
  Pose3 T_map_base() const;  // where the LIDAR scans from (truth in simulation)
  const LidarDriver& lidar() const { return *lidar_; }
  bool has_motion() const { return loop_ != nullptr; }
  double time_scale() const;
  double Now() const;  // rover time, s
  bool lost() const { return lost_.load(); }

  // The seed AcquireScan uses for scan `scan_id` when none is requested (SplitMix64 of the
  // world seed and the id: distinct, reproducible per world).
  static uint64_t DerivedNoiseSeed(uint64_t world_seed, int64_t scan_id);

  // Health watchers (the gRPC health service): called after every state change and fix.
  void SetHealthListener(std::function<void()> listener);

 private:
  Status RequireMotion(const char* what) const;
  Status CheckApprover(const Lease& lease, const api::Principal& by, int64_t plan_id,
                       const char* what) const;
  // The store's byte budget: evicts the oldest scans (and their meshes) but `keep_id`.
  void EvictLocked(int64_t keep_id);
  Result<StateMachine::Guard> BeginActivity(Activity activity, const std::string& what);
  void AddEvent(const std::string& kind, const std::string& message,
                RoverState from = RoverState::kIdle, RoverState to = RoverState::kIdle);
  // An event stamped at rover time `t_s` (an instant taken before the loop could move on).
  void AddEventAt(double t_s, const std::string& kind, const std::string& message,
                  RoverState from = RoverState::kIdle, RoverState to = RoverState::kIdle);
  void OnExecutionDone(const Execution& e, const ExecutionResult& r);
  void SamplerLoop();
  void RefreshPlanPending();
  TelemetrySample Sample() const;
  // The sample of a step's snapshot with the rover's state as it was during that step.
  TelemetrySample SampleOf(const ControlSnapshot& snapshot, RoverState state) const;

  // Lockstep: the rover's state during the last step (loop thread only). The sample taken when
  // the loop stands still carries it, not the state a request may be changing at that moment.
  RoverState step_state_ = RoverState::kIdle;

  std::unique_ptr<LidarDriver> lidar_;
  std::unique_ptr<ImuDriver> imu_;
  std::unique_ptr<WheelOdometryDriver> wheels_;
  std::unique_ptr<CompassDriver> compass_;
  std::unique_ptr<DriveActuator> drive_;
  std::unique_ptr<SimulatedWorld> world_;
  std::unique_ptr<RoverMap> map_;
  const uint64_t world_seed_;
  const RoverConfig config_;
  const WallClock& wall_;

  StateMachine machine_;
  LeaseManager leases_;
  PlanBook plans_;
  RequestLog requests_;
  AuditLog audit_;
  TelemetryHub hub_;
  std::unique_ptr<ControlLoop> loop_;

  mutable std::mutex mutex_;  // guards everything below
  Pose3 T_map_base_fixed_;    // the scan-only rover's pose
  std::map<int64_t, KeptScan> scans_;
  std::map<int64_t, KeptMesh> meshes_;
  size_t store_bytes_ = 0;     // of scans_ and meshes_
  int64_t evicted_up_to_ = 0;  // every scan id <= this was evicted (or never kept)
  int64_t next_id_ = 1;
  std::condition_variable activity_done_;
  std::deque<RoverEventRecord> events_;
  int64_t next_event_ = 1;
  std::string estop_by_, estop_reason_;
  int64_t estop_count_ = 0;
  double estop_t_s_ = 0.0;
  std::string fault_;
  std::string pose_source_ = "start";
  double odometer_at_fix_ = 0.0;
  // The last applied fix's weakest direction and the axes it left to the odometry.
  double fix_sigma_position_m_ = 0.0;
  double fix_sigma_yaw_rad_ = 0.0;
  std::vector<std::string> fix_free_axes_;
  std::shared_ptr<StateMachine::Guard> drive_guard_;
  std::function<void()> health_listener_;
  std::atomic<bool> lost_{false};

  std::atomic<bool> sampling_{false};
  std::thread sampler_;
};

}  // namespace terramesh::rover
