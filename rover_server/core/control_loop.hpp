// The rover's control loop and segment executor (docs/api.md, "Execution"): one thread that,
// every control period of rover time, advances the simulated world (when there is one), polls the
// IMU, wheels and compass drivers into 3D odometry (common/estimation Odometry3D), watches every
// driver's health, runs the path follower (common/guidance) while a segment executes, and sends
// the drive its command. Rover time advances by one period per step, on one of two clocks
// (docs/api.md, "Time"):
//   - wall: the loop runs continuously and paces rover time against the wall clock at time_scale
//     rover seconds per wall second (real hardware, consoles that want real-time feel);
//   - lockstep: rover time advances only by steps that are owed — while a segment is driven, and
//     for the modelled duration of an activity (AdvanceFor: a scan's acquisition time, a mesh's,
//     a localisation's, a plan's) — and the loop runs them as fast as the machine allows, so the
//     same requests give the same rover, step for step, whatever the machine's load.
//
// Safety, checked at the top of every step, before the command is computed: a latched E-stop, a
// stop request (CancelExecution, the call cancelled or past its deadline, the lease returned), an
// expired approval, a lost lease, every client silent for link_timeout_s, a driver not OK — each
// commands zero speed in that very step, so the commanded speed is zero within one control period.
// Plain C++, no gRPC.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/estimation/odometry3d.hpp"
#include "common/estimation/track_estimator.hpp"
#include "common/guidance/path.hpp"
#include "common/guidance/path_follower.hpp"
#include "rover_server/core/clock.hpp"
#include "rover_server/drivers/sensors.hpp"

namespace terramesh::rover {

enum class ExecutionOutcome {
  kReached,
  kEmergencyStop,
  kCancelled,
  kApprovalExpired,
  kLeaseLost,
  kLinkLost,
  kSensorFault,
  kDeadlineExceeded,
  kTimeout,
  kDriveError,
};
std::string_view ToString(ExecutionOutcome outcome);  // "reached", "emergency_stop", ...

struct ControlConfig {
  double control_rate_hz = 100.0;  // the IMU, estimator and controller rate (rover time)
  bool lockstep = false;           // the lockstep clock (see above); else the wall clock
  double time_scale = 1.0;         // wall clock: rover seconds per wall second
  double link_timeout_s = 5.0;     // wall: every client silent this long while driving -> stop
  double settle_s = 1.0;           // rover time standing still after the end before "reached"
  double stop_settle_s = 0.5;      // rover time at zero command before a stopped run reports
  double fault_clear_s = 0.5;      // rover time every driver must be OK to clear a sensor fault
  // A segment may take at most timeout_factor * length / max speed + timeout_margin_s.
  double timeout_factor = 4.0;
  double timeout_margin_s = 60.0;
  guidance::PathFollowerConfig follower;
  estimation::Odometry3DConfig odometry;
  // The IMU's mounting on the chassis (the robot file's imu.mounting): readings are brought to the
  // base frame before the estimator sees them (estimation::ImuToBase).
  estimation::SensorMounting imu_mounting;
  Status Validate() const;
};

struct ExecutionProgress {
  double t_s = 0.0;  // rover time
  double progress_m = 0.0, length_m = 0.0, cross_track_m = 0.0;
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;
  double v_commanded_mps = 0.0, omega_commanded_radps = 0.0;
  bool final_approach = false;
};

struct ExecutionResult {
  ExecutionOutcome outcome = ExecutionOutcome::kReached;
  std::string message;
  Pose3 T_map_base_estimated = Pose3::Identity();
  std::optional<Pose3> T_map_base_true;
  double end_error_estimated_m = 0.0;
  double end_error_true_m = 0.0;  // when the truth is known
  double distance_m = 0.0;        // true odometer (sim) or odometry distance
  double duration_s = 0.0;        // rover time
  double wall_s = 0.0;
  int64_t control_steps = 0;
  double max_cross_track_m = 0.0;
};

// What the executor needs to drive one approved segment.
struct SegmentJob {
  int64_t plan_id = 0;
  int32_t segment_index = 0;
  guidance::Path path;               // plan plane, from the segment's start to its end
  Time approval_expires{};           // wall clock
  std::function<bool()> lease_held;  // polled every step
};

// One segment being driven; shared by the loop and any number of watchers.
class Execution {
 public:
  int64_t plan_id() const { return plan_id_; }
  int32_t segment_index() const { return segment_index_; }
  ExecutionProgress progress() const;
  // The progress when the drive started (zero along the segment, the pose it started from).
  ExecutionProgress start_progress() const;
  // Waits until done or the timeout; the result once done.
  std::optional<ExecutionResult> WaitDone(std::chrono::milliseconds timeout) const;
  std::optional<ExecutionResult> result() const;
  // Asks the loop to stop (applied at its next step). The first request wins.
  void RequestStop(ExecutionOutcome outcome, const std::string& message);

 private:
  friend class ControlLoop;
  int64_t plan_id_ = 0;
  int32_t segment_index_ = 0;
  mutable std::mutex mutex_;
  mutable std::condition_variable done_cv_;
  ExecutionProgress progress_;
  ExecutionProgress start_progress_;
  std::optional<ExecutionResult> result_;
  std::optional<std::pair<ExecutionOutcome, std::string>> stop_request_;
};

// What telemetry and status read.
struct ControlSnapshot {
  double t_s = 0.0;
  Time wall{};
  bool initialized = false;  // odometry started (the first IMU sample arrived)
  estimation::EstimatedPose estimate;
  std::optional<Pose3> T_map_base_true;
  double v_commanded_mps = 0.0, omega_commanded_radps = 0.0;
  double v_measured_mps = 0.0, omega_measured_radps = 0.0;
  bool driving = false;
  int64_t plan_id = 0;
  int32_t segment_index = -1;
  double progress_m = 0.0, segment_length_m = 0.0, cross_track_m = 0.0;
  double rho_m = 0.0, alpha_rad = 0.0, beta_rad = 0.0;
  bool estop_latched = false;
  double odometer_m = 0.0;  // true distance in simulation, else odometry distance
  int64_t steps = 0;
};

struct EStopAck {
  bool was_driving = false;
  double applied_after_s = 0.0;  // rover time from the request to the step that applied it
  double v_commanded_mps = 0.0;  // after the stop
};

struct ControlDrivers {
  ImuDriver* imu = nullptr;  // all required, owned by the caller, outliving the loop
  WheelOdometryDriver* wheels = nullptr;
  CompassDriver* compass = nullptr;
  DriveActuator* drive = nullptr;
  SimulatedWorld* world = nullptr;  // advanced by the loop's clock when set (simulation)
};

class ControlLoop {
 public:
  // Listener for sensor faults: a description when one starts, nullopt when all drivers are OK
  // again. Called from the loop thread.
  using FaultListener = std::function<void(std::optional<std::string>)>;
  // Called from the loop thread when an execution ends (before its watchers are woken).
  using DoneListener = std::function<void(const Execution&, const ExecutionResult&)>;

  // The rover starts standing at T_map_base_start, which it knows (yaw from it, tilt from the
  // first IMU sample).
  ControlLoop(const ControlConfig& config, const ControlDrivers& drivers,
              const Pose3& T_map_base_start, const WallClock& wall);
  ~ControlLoop();  // stops the thread

  void SetFaultListener(FaultListener listener);
  void SetDoneListener(DoneListener listener);
  void Start();
  void Stop();

  double Now() const;  // rover time, seconds since the start (the epoch in simulation)
  double period_s() const { return 1.0 / config_.control_rate_hz; }
  const ControlConfig& config() const { return config_; }
  ControlSnapshot Snapshot() const;
  std::vector<DriverHealth> Health() const;
  // OK when every driver is OK; otherwise FailedPrecondition naming the first that is not.
  Status SensorsReady() const;

  // Any client message (the link watchdog's keep-alive), wall clock.
  void NoteClientActivity();

  // Lockstep: runs the steps of `seconds` of rover time (rounded up to whole periods) and returns
  // once they ran; the rover stands still meanwhile unless a segment is being driven. The wall
  // clock: returns at once (rover time runs by itself).
  void AdvanceFor(double seconds);

  // Called on the loop thread after every step with the step's snapshot (lockstep telemetry), and
  // with idle = true once more when the loop has run every owed step and stands still.
  using StepListener = std::function<void(const ControlSnapshot&, bool idle)>;
  void SetStepListener(StepListener listener);

  // Starts driving. FailedPrecondition while another segment runs, while E-stopped, or when a
  // driver is not OK.
  Result<std::shared_ptr<Execution>> Execute(SegmentJob job);
  std::shared_ptr<Execution> current() const;

  // Latches the stop and waits (up to 2 s wall) until the loop applied it.
  EStopAck EmergencyStop();
  void ClearEmergencyStop();
  bool estop_latched() const { return estop_.load(); }

  // Sets the estimate to T_map_base (a localisation fix), keeping the gyro bias and attitude
  // covariance; position sigma and yaw sigma become the given ones. Refused while driving.
  Status CorrectPose(const Pose3& T_map_base, double position_sigma_m, double yaw_sigma_rad);
  // Sets the estimate to T_map_base with the error covariance of a partial fix
  // (localization::FixVerdict): the (δp, δθ) error becomes keep · error + fix error, Cov(fix error)
  // = added; the gyro bias error and its correlations follow the kept part. Refused while driving.
  Status CorrectPose(const Pose3& T_map_base, const Eigen::Matrix<double, 6, 6>& keep,
                     const Eigen::Matrix<double, 6, 6>& added);

  // Runs n steps on the caller's thread (tests with time_scale 0 and no Start()).
  void StepForTest(int64_t n);

 private:
  void Run();
  void RunLockstep();
  void WakeLockstep();
  void Step();
  // The result of the running execution, which ends (state_mutex_ held).
  ExecutionResult Finish(ExecutionOutcome outcome, const std::string& message);

  const ControlConfig config_;
  const ControlDrivers drivers_;
  const WallClock& wall_;
  const Pose3 T_start_;

  std::thread thread_;
  std::atomic<bool> running_{false};

  // Lockstep: steps owed by AdvanceFor, and the steps run so far (the waiters' progress).
  std::mutex owed_mutex_;
  std::condition_variable owed_cv_;
  int64_t owed_steps_ = 0;
  int64_t owed_done_ = 0;
  std::atomic<bool> driving_{false};        // an execution runs (set under state_mutex_)
  std::atomic<bool> estop_pending_{false};  // a stop not yet applied by a step
  StepListener step_listener_;
  std::atomic<int64_t> last_client_ns_;

  // Loop state (loop thread only, except under state_mutex_ for snapshot/correction).
  mutable std::mutex state_mutex_;
  estimation::Odometry3D odometry_;
  estimation::ImuToBase imu_to_base_;
  int64_t step_ = 0;
  double t_s_ = 0.0;
  double step_start_t_s_ = 0.0;  // rover time at the start of the last step (paired with its wall)
  DriveCommandSpeeds command_;
  ControlSnapshot snapshot_;
  std::vector<DriverHealth> health_;
  bool fault_ = false;
  double healthy_since_s_ = 0.0;
  std::optional<Pose3> pending_correction_;
  double correction_position_sigma_m_ = 0.0, correction_yaw_sigma_rad_ = 0.0;

  // Execution.
  std::shared_ptr<Execution> execution_;  // under state_mutex_
  std::optional<guidance::PathFollower> follower_;
  Time exec_wall_start_{};
  double exec_t_start_ = 0.0, exec_distance_start_ = 0.0, exec_max_cross_ = 0.0;
  int64_t exec_steps_ = 0;
  std::optional<double> finished_at_s_;
  std::optional<double> stopping_since_s_;
  std::optional<std::pair<ExecutionOutcome, std::string>> stopping_;
  SegmentJob job_;

  // E-stop.
  std::atomic<bool> estop_{false};
  std::atomic<int64_t> estop_request_seq_{0};
  int64_t estop_applied_seq_ = 0;  // under state_mutex_
  double estop_request_t_s_ = 0.0;
  std::condition_variable estop_cv_;
  EStopAck last_ack_;

  FaultListener fault_listener_;
  DoneListener done_listener_;
};

}  // namespace terramesh::rover
