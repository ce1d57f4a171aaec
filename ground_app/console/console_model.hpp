// The operator console's model and controller (docs/operator-guide.md, "The console"):
// plain C++ (no ImGui, no gRPC). The UI draws Snapshot() each frame and calls the command methods,
// which return at once; the RoverLink calls run on worker threads:
//   - the link thread: connection, GetStatus (round-trip time), lease keep-alive, telemetry
//     drain, the map mesh (fetched once per map version);
//   - the command thread: lease take/return, cost functions, plan, approve, reject;
//   - the drive thread: ExecuteSegment (long: it streams progress until the segment ends);
//   - the E-stop thread: EmergencyStop alone, so a stop is never queued behind a slow call;
//   - the archive thread: reading an archive (SQLite) off the UI thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/core/triangle_mesh.hpp"
#include "ground_app/console/mesh_picker.hpp"
#include "ground_app/console/orbit_camera.hpp"
#include "ground_app/link/rover_link.hpp"
#include "ground_app/model/archive_view.hpp"
#include "ground_app/model/rover_reports.hpp"

namespace terramesh::ground {

struct ConsoleConfig {
  double status_period_s = 0.25;      // GetStatus (and the link's round-trip time) this often
  double reconnect_period_s = 1.0;    // a failed connection is retried this often
  double telemetry_rate_hz = 50.0;    // asked of StreamTelemetry
  size_t telemetry_capacity = 30000;  // samples kept (10 min at 50 Hz); pause keeps them all
  size_t event_capacity = 500;        // log entries kept (unacknowledged alarms are never dropped)
  double approval_valid_for_s = 600.0;
  double nominal_speed_mps = 0.25;  // for the segments' estimated time (the Astolfi max speed)
  double segment_min_length_m = 20.0, segment_max_length_m = 30.0;
  // The coarse copy of the map drawn while the camera moves (MapView::preview_mesh): decimated
  // (common/terrain, seed §2.3) to at most preview_max_faces under the bound preview_max_error_m;
  // when the bound stops it above the budget, the bound is doubled and the full mesh decimated
  // again, at most preview_max_doublings times.
  int64_t preview_max_faces = 50000;
  double preview_max_error_m = 0.05;
  int32_t preview_max_doublings = 4;
};

// The coarse copy of a map for camera motion (ConsoleConfig::preview_*): vertex decimation of
// the full mesh (seed §2.3; docs/terrain.md §Decimation) with target_faces = the budget, the
// bound doubled until the budget is met. `mesh` is `full` itself when full has at most
// preview_max_faces faces or cannot be decimated (then `warning` says why).
struct PreviewMesh {
  std::shared_ptr<const TriangleMesh> mesh;
  double error_m = 0.0;  // the bound used: every vertex of full within it of mesh's surface
  double make_ms = 0.0;
  std::string warning;  // "" : within the budget
};
PreviewMesh MakePreviewMesh(const std::shared_ptr<const TriangleMesh>& full,
                            const ConsoleConfig& config);

// Makes a link to an address (ConnectGrpc in the app, a fake in tests).
using LinkFactory = std::function<Result<std::unique_ptr<RoverLink>>(const std::string& address)>;

enum class LinkState { kDisconnected, kConnecting, kConnected, kLost };
const char* ToString(LinkState state);

enum class Severity { kInfo, kWarning, kAlarm };

struct ConsoleEvent {
  int64_t id = 0;    // 1, 2, ... per console
  double t_s = 0.0;  // console seconds (since the model started)
  Severity severity = Severity::kInfo;
  std::string source;  // "link", "rover", "lease", "plan", "drive", "e-stop", "archive"
  std::string text;
  bool acknowledged = false;  // alarms stay until acknowledged; others are born acknowledged
};

// A command the rover (or the link) refused, with its reason as the server gave it.
struct Refusal {
  double t_s = 0.0;
  std::string action;  // "approve segment 2", "plan", ...
  std::string reason;
};

struct TelemetrySample {
  double t_s = 0.0;        // console seconds when it arrived
  double rover_t_s = 0.0;  // rover time (Unix seconds)
  int64_t sequence = 0;
  RoverState state = RoverState::kUnknown;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // estimated, map frame
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();     // roll, pitch, yaw (estimated)
  bool has_truth = false;
  Eigen::Vector3d true_position_m = Eigen::Vector3d::Zero();
  double true_yaw_rad = 0.0;
  double v_mps = 0.0, omega_radps = 0.0, cross_track_m = 0.0, alpha_rad = 0.0, sigma_m = 0.0;
};

struct SegmentRow {
  int32_t index = 0;
  double length_m = 0.0, cost = 0.0, max_slope_rad = 0.0;
  double est_time_s = 0.0;  // length / ConsoleConfig::nominal_speed_mps
  uint64_t hash = 0;
  // "proposed", "approved", "executing", "done", "rejected", "stopped"
  std::string state = "proposed";
  std::string decided_by;  // the operator who approved or rejected it
  Time expires_at{};       // of the approval (wall clock)
  std::string rejection_reason;
  double progress_m = 0.0;  // while executing
  std::string outcome;      // how driving ended
  std::vector<Eigen::Vector3d> waypoints_map;
};

struct PlanView {
  int64_t plan_id = 0;
  int64_t map_version = 0;
  std::string cost_profile;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero(), goal_m = Eigen::Vector3d::Zero();
  double length_m = 0.0, cost = 0.0, max_slope_rad = 0.0, compute_s = 0.0;
  int64_t nodes_expanded = 0;
  std::vector<SegmentRow> segments;
};

struct MapView {
  int64_t generation = 0;  // bumps whenever the mesh changes (the UI uploads it once per bump)
  int64_t version = 0;     // the rover's map version this mesh is (0: none yet)
  std::string origin;      // "rover" or "archive mesh N"
  std::shared_ptr<const TriangleMesh> mesh;  // map frame; shared with the UI, never modified
  // Drawn while the camera moves; made for each mesh on the model's preview thread, so it comes
  // after the mesh: it belongs to the mesh when preview_generation == generation (null until
  // then; the UI draws the full mesh while moving meanwhile). Every vertex of `mesh` lies within
  // preview_error_m of its surface; its vertices are a subset of the mesh's and face_source follows
  // its faces. The same pointer as `mesh` when the mesh has at most
  // ConsoleConfig::preview_max_faces faces (or could not be decimated). Picking uses `mesh`, never
  // this.
  std::shared_ptr<const TriangleMesh> preview_mesh;
  int64_t preview_generation = 0;  // the generation preview_mesh was made for
  double preview_error_m = 0.0;    // the decimation bound used (0: the preview is the mesh)
  double preview_make_ms = 0.0;    // time to make it (worker thread)
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero(), max_m = Eigen::Vector3d::Zero();
  int64_t fetches = 0;                  // GetMesh(0) calls made: one per map version
  std::vector<MapReport::Entry> scans;  // scan footprints (scanner poses)
};

struct ArchiveBrowser {
  std::string path;
  bool loading = false;
  std::string error;
  std::optional<ArchiveListing> listing;
  int64_t mission_id = -1;                    // the selected mission
  std::vector<db::Archive::MeshInfo> meshes;  // of the selected mission (records without meshes)
  std::vector<db::PlanRecord> plans;
  std::vector<db::ApprovalRecord> approvals;  // of the plans listed
  std::vector<Eigen::Vector3d> replay_path;   // driven (estimated), oldest first
  std::vector<Eigen::Vector3d> replay_truth;
};

struct ConsoleSnapshot {
  int64_t serial = 0;  // bumps on every change
  double t_s = 0.0;    // console seconds at the snapshot
  // Link.
  std::string address;
  LinkState link_state = LinkState::kDisconnected;
  std::string link_error;
  double rtt_ms = -1.0;           // of the last GetStatus (-1: none yet)
  double telemetry_age_s = -1.0;  // since the last telemetry sample arrived (-1: none yet)
  int64_t telemetry_received = 0;
  std::optional<RoverStatusReport> status;
  double status_age_s = -1.0;
  // Who the rover says this console is (its credentials), and whether the link is mTLS.
  std::string identity;       // "" until the first status
  std::string identity_role;  // "observer", "operator", "supervisor"
  bool transport_secure = false;
  // Lease.
  bool lease_held = false;  // by this console
  uint64_t lease_epoch = 0;
  double lease_timeout_s = 0.0;
  int64_t lease_renewals = 0;
  // E-stop.
  int64_t estops_pressed = 0, estops_sent = 0, estops_confirmed = 0;
  std::string estop_result;
  // Map, picking, goal.
  MapView map;
  std::optional<RayHit> pick, previous_pick;  // the last two picks (a distance between them)
  std::optional<Eigen::Vector2d> goal_m;
  // Cost functions and parameters (the selected function's, with units).
  std::vector<CostFunctionInfo> cost_functions;
  std::string cost_function;
  std::vector<std::pair<std::string, double>> parameters;
  // Plan and driving.
  std::optional<PlanView> plan;
  // The plans before it, newest first (at most kComparedPlans), to compare cost functions and
  // parameters: drawn faintly in the 3-D view and listed beside the current one.
  static constexpr size_t kComparedPlans = 3;
  std::vector<PlanView> previous_plans;
  std::string busy;  // what the command thread is doing ("" idle)
  bool driving = false;
  std::vector<Refusal> refusals;  // every refusal, oldest first
  // Telemetry (the window ending at the pause time when paused), driven path, log.
  std::vector<TelemetrySample> telemetry;
  bool telemetry_paused = false;
  double telemetry_window_s = 60.0;
  size_t telemetry_stored = 0;
  std::vector<Eigen::Vector3d> driven_path_m;
  std::vector<ConsoleEvent> events;
  int64_t unacknowledged_alarms = 0;
  ArchiveBrowser archive;
};

class ConsoleModel {
 public:
  ConsoleModel(ConsoleConfig config, LinkFactory factory);
  ~ConsoleModel();  // stops the threads (a call in flight finishes first)
  ConsoleModel(const ConsoleModel&) = delete;
  ConsoleModel& operator=(const ConsoleModel&) = delete;

  ConsoleSnapshot Snapshot() const;
  const ConsoleConfig& config() const { return config_; }

  // --- Commands: each returns at once ----------------------------------------------------------
  void Connect(const std::string& address);
  void Disconnect();
  void TakeLease();
  void ReturnLease();
  // Sends EmergencyStop at once on its own thread, whatever else is in flight.
  void EmergencyStop(const std::string& reason);
  // Clears a latched E-stop (needs the lease; a refusal is kept with its reason).
  void ClearEmergencyStop();
  void SelectCostFunction(const std::string& name);  // parameters reset to their defaults
  void SetParameter(const std::string& name, double value);
  // Casts the ray into the map mesh (synchronous: O(faces)); the hit becomes the pick.
  std::optional<RayHit> Pick(const Ray& ray);
  void SetGoal(const Eigen::Vector2d& goal_m);
  void RequestPlan();
  void Approve(int32_t segment_index);
  void Reject(int32_t segment_index, const std::string& reason);
  void Execute(int32_t segment_index);
  void AcknowledgeAlarms();
  void SetTelemetryPaused(bool paused);
  void SetTelemetryWindow(double window_s);
  void OpenArchive(const std::string& path);
  void SelectArchiveMission(int64_t mission_id);
  void LoadArchiveMesh(int64_t mesh_id);  // into the 3-D view (map frame)

 private:
  struct State;
  class Worker;
  void LinkLoop();
  void EStopLoop();
  std::shared_ptr<RoverLink> CurrentLink() const;
  void Log(Severity severity, const std::string& source, const std::string& text);
  void Refuse(const std::string& action, const Error& error);
  // What a segment command needs from the current plan (copied under the mutex, which the caller
  // holds): refused with the reason when there is no link or no such segment.
  struct SegmentTarget {
    LeaseToken lease;
    int64_t plan_id = 0;
    uint64_t hash = 0;
  };
  std::optional<SegmentTarget> TargetSegmentLocked(const std::string& action, const RoverLink* link,
                                                   int32_t segment_index);
  // Runs a lease-holder call (ReturnLease, ClearEmergencyStop) on the command thread with this
  // console's lease; on success `done` runs under the mutex, a failure is kept as a refusal.
  void PostLeaseCall(const std::string& action, const std::string& id_prefix,
                     std::function<Status(RoverLink&, const std::string&, const LeaseToken&)> call,
                     std::function<void()> done);
  std::string NextRequestId(const std::string& what);
  void FetchMapIfNew(RoverLink& link, int64_t version);
  // With the state's lock held, after the map's mesh changed: the preview at once when the mesh
  // is within its budget, else made on the preview thread and published if the mesh is current.
  void StartPreview(const std::string& source);
  void Drive(int32_t segment_index);
  double Seconds() const;

  ConsoleConfig config_;
  LinkFactory factory_;
  std::unique_ptr<State> state_;
  std::unique_ptr<Worker> commands_, drive_, archive_, preview_;
};

}  // namespace terramesh::ground
