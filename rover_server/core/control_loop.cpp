#include "rover_server/core/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace terramesh::rover {
namespace {

guidance::Pose2 ToPose2(const Pose3& T) {
  return {T.translation().x(), T.translation().y(), YawOf(T)};
}

std::string Fixed(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

}  // namespace

std::string_view ToString(ExecutionOutcome outcome) {
  switch (outcome) {
    case ExecutionOutcome::kReached:
      return "reached";
    case ExecutionOutcome::kEmergencyStop:
      return "emergency_stop";
    case ExecutionOutcome::kCancelled:
      return "cancelled";
    case ExecutionOutcome::kApprovalExpired:
      return "approval_expired";
    case ExecutionOutcome::kLeaseLost:
      return "lease_lost";
    case ExecutionOutcome::kLinkLost:
      return "link_lost";
    case ExecutionOutcome::kSensorFault:
      return "sensor_fault";
    case ExecutionOutcome::kDeadlineExceeded:
      return "deadline_exceeded";
    case ExecutionOutcome::kTimeout:
      return "timeout";
    case ExecutionOutcome::kDriveError:
      return "drive_error";
  }
  return "?";
}

Status ControlConfig::Validate() const {
  const auto positive = [](const char* name, double v) -> Status {
    if (!std::isfinite(v) || v <= 0.0) {
      return InvalidArgument(std::string("control.") + name + ": " + std::to_string(v) +
                             " must be > 0");
    }
    return Status::Ok();
  };
  TM_RETURN_IF_ERROR(positive("rate_hz", control_rate_hz));
  TM_RETURN_IF_ERROR(positive("time_scale", time_scale));
  TM_RETURN_IF_ERROR(positive("link_timeout_s", link_timeout_s));
  TM_RETURN_IF_ERROR(positive("timeout_factor", timeout_factor));
  if (!std::isfinite(settle_s) || settle_s < 0.0 || !std::isfinite(stop_settle_s) ||
      stop_settle_s < 0.0 || !std::isfinite(fault_clear_s) || fault_clear_s < 0.0 ||
      !std::isfinite(timeout_margin_s) || timeout_margin_s < 0.0) {
    return InvalidArgument(
        "control: settle_s, stop_settle_s, fault_clear_s, timeout_margin_s "
        "must be >= 0");
  }
  if (control_rate_hz > 1000.0) {
    return InvalidArgument("control.rate_hz: " + std::to_string(control_rate_hz) +
                           " (at most 1000)");
  }
  TM_RETURN_IF_ERROR(follower.Validate());
  TM_RETURN_IF_ERROR(odometry.Validate());
  return Status::Ok();
}

ExecutionProgress Execution::progress() const {
  std::lock_guard lock(mutex_);
  return progress_;
}

ExecutionProgress Execution::start_progress() const {
  std::lock_guard lock(mutex_);
  return start_progress_;
}

std::optional<ExecutionResult> Execution::WaitDone(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  done_cv_.wait_for(lock, timeout, [this] { return result_.has_value(); });
  return result_;
}

std::optional<ExecutionResult> Execution::result() const {
  std::lock_guard lock(mutex_);
  return result_;
}

void Execution::RequestStop(ExecutionOutcome outcome, const std::string& message) {
  std::lock_guard lock(mutex_);
  if (!stop_request_ && !result_) stop_request_ = std::make_pair(outcome, message);
}

ControlLoop::ControlLoop(const ControlConfig& config, const ControlDrivers& drivers,
                         const Pose3& T_map_base_start, const WallClock& wall)
    : config_(config),
      drivers_(drivers),
      wall_(wall),
      T_start_(T_map_base_start),
      last_client_ns_(ToUnixNanos(wall.Now())),
      odometry_(config.odometry),
      imu_to_base_(config.imu_mounting) {
  TM_CHECK(config_.Validate().ok()) << config_.Validate().error().message;
  TM_CHECK(drivers_.imu && drivers_.wheels && drivers_.compass && drivers_.drive);
  snapshot_.estimate.T_map_base = T_start_;
  snapshot_.T_map_base_true =
      drivers_.world ? std::optional<Pose3>(drivers_.world->T_map_base_true()) : std::nullopt;
  health_ = {drivers_.imu->Health(0.0), drivers_.wheels->Health(0.0), drivers_.compass->Health(0.0),
             drivers_.drive->Health(0.0)};
}

ControlLoop::~ControlLoop() { Stop(); }

void ControlLoop::SetFaultListener(FaultListener listener) {
  std::lock_guard lock(state_mutex_);
  fault_listener_ = std::move(listener);
}

void ControlLoop::SetDoneListener(DoneListener listener) {
  std::lock_guard lock(state_mutex_);
  done_listener_ = std::move(listener);
}

void ControlLoop::Start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { Run(); });
}

void ControlLoop::Stop() {
  if (!running_.exchange(false)) return;
  WakeLockstep();
  if (thread_.joinable()) thread_.join();
}

double ControlLoop::Now() const {
  std::lock_guard lock(state_mutex_);
  if (config_.lockstep) return t_s_;  // rover time stands still between owed steps
  // Between steps rover time runs on at time_scale from the start of the last step (rover time
  // and wall time of the same instant), at most one period ahead, so a request's rover time falls
  // inside the period it arrived in.
  const double since = ToSeconds(wall_.Now() - snapshot_.wall) * config_.time_scale;
  return step_start_t_s_ + std::clamp(since, 0.0, period_s() * (1.0 - 1e-9));
}

ControlSnapshot ControlLoop::Snapshot() const {
  std::lock_guard lock(state_mutex_);
  return snapshot_;
}

std::vector<DriverHealth> ControlLoop::Health() const {
  std::lock_guard lock(state_mutex_);
  return health_;
}

Status ControlLoop::SensorsReady() const {
  std::lock_guard lock(state_mutex_);
  for (const DriverHealth& h : health_) {
    if (!h.ok()) return FailedPrecondition("sensor not ready: " + h.Describe());
  }
  if (!odometry_.initialized()) {
    return FailedPrecondition("odometry not started: no IMU sample yet");
  }
  return Status::Ok();
}

void ControlLoop::NoteClientActivity() { last_client_ns_.store(ToUnixNanos(wall_.Now())); }

Result<std::shared_ptr<Execution>> ControlLoop::Execute(SegmentJob job) {
  std::lock_guard lock(state_mutex_);
  if (execution_) {
    return FailedPrecondition("the rover is DRIVING segment " +
                              std::to_string(execution_->segment_index()) + " of plan " +
                              std::to_string(execution_->plan_id()));
  }
  if (estop_.load()) return FailedPrecondition("the rover is E_STOPPED");
  for (const DriverHealth& h : health_) {
    if (!h.ok()) return FailedPrecondition("no motion on stale sensor data: " + h.Describe());
  }
  if (!odometry_.initialized()) return FailedPrecondition("odometry not started: no IMU data");
  auto e = std::make_shared<Execution>();
  e->plan_id_ = job.plan_id;
  e->segment_index_ = job.segment_index;
  e->progress_.length_m = job.path.length_m();
  e->progress_.t_s = t_s_;
  e->progress_.T_map_base_estimated = snapshot_.estimate.T_map_base;
  e->progress_.T_map_base_true = snapshot_.T_map_base_true;
  e->start_progress_ = e->progress_;
  follower_.emplace(job.path, config_.follower);
  job_ = std::move(job);
  exec_wall_start_ = wall_.Now();
  exec_t_start_ = t_s_;
  exec_distance_start_ = snapshot_.odometer_m;
  exec_max_cross_ = 0.0;
  exec_steps_ = 0;
  finished_at_s_.reset();
  stopping_since_s_.reset();
  stopping_.reset();
  execution_ = e;
  // Driving starts with a fresh link: the call that started it is a client message.
  last_client_ns_.store(ToUnixNanos(wall_.Now()));
  driving_ = true;
  if (config_.lockstep) WakeLockstep();
  return e;
}

std::shared_ptr<Execution> ControlLoop::current() const {
  std::lock_guard lock(state_mutex_);
  return execution_;
}

EStopAck ControlLoop::EmergencyStop() {
  std::unique_lock lock(state_mutex_);
  if (config_.lockstep) {
    estop_request_t_s_ = t_s_;
  } else {
    const double since = ToSeconds(wall_.Now() - snapshot_.wall) * config_.time_scale;
    estop_request_t_s_ = step_start_t_s_ + std::clamp(since, 0.0, period_s() * (1.0 - 1e-9));
  }
  estop_.store(true);
  const int64_t seq = ++estop_request_seq_;
  if (!running_.load()) {
    // No loop thread (tests stepping by hand): the next StepForTest applies it.
    return EStopAck{execution_ != nullptr, 0.0, 0.0};
  }
  if (config_.lockstep && execution_ == nullptr) {
    // No step is owed: the stop is applied now (nothing moves between steps).
    estop_applied_seq_ = seq;
    last_ack_ = EStopAck{false, 0.0, 0.0};
    return last_ack_;
  }
  if (config_.lockstep) {
    estop_pending_ = true;  // the lockstep loop applies it at its next step
    WakeLockstep();
  }
  estop_cv_.wait_for(lock, std::chrono::seconds(2), [&] { return estop_applied_seq_ >= seq; });
  return last_ack_;
}

void ControlLoop::ClearEmergencyStop() { estop_.store(false); }

Status ControlLoop::CorrectPose(const Pose3& T_map_base, double position_sigma_m,
                                double yaw_sigma_rad) {
  std::lock_guard lock(state_mutex_);
  if (execution_) return FailedPrecondition("cannot correct the pose while DRIVING");
  if (!odometry_.initialized()) return FailedPrecondition("odometry not started");
  const auto& filter = odometry_.filter();
  estimation::Matrix9d P = filter.covariance();
  // Position: the fix's sigma, uncorrelated with the rest; yaw: scaled to the fix's sigma.
  P.block<3, 9>(estimation::kPositionIndex, 0).setZero();
  P.block<9, 3>(0, estimation::kPositionIndex).setZero();
  P.block<3, 3>(estimation::kPositionIndex, estimation::kPositionIndex) =
      Eigen::Matrix3d::Identity() * position_sigma_m * position_sigma_m;
  const double yaw_var = filter.YawVariance();
  if (yaw_var > yaw_sigma_rad * yaw_sigma_rad && yaw_var > 0.0) {
    const double s = yaw_sigma_rad / std::sqrt(yaw_var);
    P.block<3, 3>(estimation::kAttitudeIndex, estimation::kAttitudeIndex) *= s * s;
    P.block<3, 3>(estimation::kAttitudeIndex, estimation::kBiasIndex) *= s;
    P.block<3, 3>(estimation::kBiasIndex, estimation::kAttitudeIndex) *= s;
  }
  odometry_.Initialize(t_s_, Eigen::Quaterniond(T_map_base.rotation()),
                       Eigen::Vector3d(T_map_base.translation()), filter.gyro_bias(), P);
  snapshot_.estimate = odometry_.Estimate();
  return Status::Ok();
}

Status ControlLoop::CorrectPose(const Pose3& T_map_base, const Eigen::Matrix<double, 6, 6>& keep,
                                const Eigen::Matrix<double, 6, 6>& added) {
  std::lock_guard lock(state_mutex_);
  if (execution_) return FailedPrecondition("cannot correct the pose while DRIVING");
  if (!odometry_.initialized()) return FailedPrecondition("odometry not started");
  const auto& filter = odometry_.filter();
  static_assert(estimation::kAttitudeIndex == estimation::kPositionIndex + 3);
  // The error after the fix is M δx + g with M = diag(keep, I) over (δp, δθ, δb): P = M P Mᵀ + N.
  estimation::Matrix9d M = estimation::Matrix9d::Identity();
  M.block<6, 6>(estimation::kPositionIndex, estimation::kPositionIndex) = keep;
  estimation::Matrix9d P = M * filter.covariance() * M.transpose();
  P.block<6, 6>(estimation::kPositionIndex, estimation::kPositionIndex) += added;
  P = 0.5 * (P + P.transpose()).eval();
  odometry_.Initialize(t_s_, Eigen::Quaterniond(T_map_base.rotation()),
                       Eigen::Vector3d(T_map_base.translation()), filter.gyro_bias(), P);
  snapshot_.estimate = odometry_.Estimate();
  return Status::Ok();
}

void ControlLoop::StepForTest(int64_t n) {
  for (int64_t i = 0; i < n; ++i) Step();
}

void ControlLoop::SetStepListener(StepListener listener) {
  std::lock_guard lock(state_mutex_);
  step_listener_ = std::move(listener);
}

void ControlLoop::AdvanceFor(double seconds) {
  if (!config_.lockstep || !(seconds > 0.0)) return;
  const int64_t n = static_cast<int64_t>(std::ceil(seconds * config_.control_rate_hz - 1e-9));
  std::unique_lock lock(owed_mutex_);
  owed_steps_ += n;
  const int64_t target = owed_done_ + owed_steps_;
  owed_cv_.notify_all();
  owed_cv_.wait(lock, [&] { return owed_done_ >= target || !running_.load(); });
}

void ControlLoop::WakeLockstep() {
  { std::lock_guard lock(owed_mutex_); }  // a waiter is either before its check or asleep
  owed_cv_.notify_all();
}

void ControlLoop::RunLockstep() {
  // Lock order: state_mutex_ before owed_mutex_ (Execute and EmergencyStop wake the loop while
  // holding the state); this thread never takes the state while holding owed_mutex_.
  while (running_.load()) {
    {
      std::unique_lock lock(owed_mutex_);
      owed_cv_.wait(lock, [&] {
        return !running_.load() || owed_steps_ > 0 || driving_.load() || estop_pending_.load();
      });
      if (!running_.load()) break;
    }
    Step();
    bool idle = false;
    {
      std::lock_guard lock(owed_mutex_);
      if (owed_steps_ > 0) {
        --owed_steps_;
        ++owed_done_;
      }
      idle = owed_steps_ == 0 && !driving_.load();
    }
    owed_cv_.notify_all();
    if (idle) {
      StepListener listener;
      ControlSnapshot snapshot;
      {
        std::lock_guard state(state_mutex_);
        listener = step_listener_;
        snapshot = snapshot_;
      }
      if (listener) listener(snapshot, /*idle=*/true);
    }
  }
  owed_cv_.notify_all();
}

void ControlLoop::Run() {
  if (config_.lockstep) {
    RunLockstep();
    return;
  }
  using Clock = std::chrono::steady_clock;
  auto wall0 = Clock::now();
  double t0 = Now();
  while (running_.load()) {
    Step();
    const double t = Snapshot().t_s;
    const auto target = wall0 + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>((t - t0) / config_.time_scale));
    const auto now = Clock::now();
    if (now < target) {
      std::this_thread::sleep_until(target);
    } else if (now - target > std::chrono::milliseconds(250)) {
      wall0 = now;  // fell behind (a loaded machine): resynchronise rather than burst
      t0 = t;
    }
  }
}

ExecutionResult ControlLoop::Finish(ExecutionOutcome outcome, const std::string& message) {
  ExecutionResult r;
  r.outcome = outcome;
  r.message = message;
  r.T_map_base_estimated = snapshot_.estimate.T_map_base;
  r.T_map_base_true = snapshot_.T_map_base_true;
  const Eigen::Vector2d end = job_.path.points().back();
  r.end_error_estimated_m = (r.T_map_base_estimated.translation().head<2>() - end).norm();
  if (r.T_map_base_true) {
    r.end_error_true_m = (r.T_map_base_true->translation().head<2>() - end).norm();
  }
  r.distance_m = snapshot_.odometer_m - exec_distance_start_;
  r.duration_s = t_s_ - exec_t_start_;
  r.wall_s = ToSeconds(wall_.Now() - exec_wall_start_);
  r.control_steps = exec_steps_;
  r.max_cross_track_m = exec_max_cross_;
  driving_ = false;
  execution_.reset();
  follower_.reset();
  return r;
}

void ControlLoop::Step() {
  std::vector<std::function<void()>> after;  // listeners, run without the lock
  std::shared_ptr<Execution> finished;
  ExecutionResult finished_result;
  {
    std::lock_guard lock(state_mutex_);
    const double dt = period_s();
    const double t = t_s_;
    const Time wall_now = wall_.Now();
    step_start_t_s_ = t;
    std::shared_ptr<Execution> e = execution_;

    // 1. Safety: decide whether motion may continue, before computing any command.
    if (estop_request_seq_.load() > estop_applied_seq_) {
      estop_applied_seq_ = estop_request_seq_.load();
      estop_pending_ = false;
      last_ack_ = EStopAck{e != nullptr, std::max(0.0, t - estop_request_t_s_), 0.0};
      estop_cv_.notify_all();
    }
    if (e && !stopping_) {
      std::optional<std::pair<ExecutionOutcome, std::string>> request;
      {
        std::lock_guard elock(e->mutex_);
        request = e->stop_request_;
      }
      const double silent_s = ToSeconds(wall_now - FromUnixNanos(last_client_ns_.load()));
      if (estop_.load()) {
        stopping_ = {ExecutionOutcome::kEmergencyStop, "emergency stop"};
      } else if (request) {
        stopping_ = request;
      } else if (wall_now >= job_.approval_expires) {
        stopping_ = {ExecutionOutcome::kApprovalExpired, "the segment's approval expired"};
      } else if (job_.lease_held && !job_.lease_held()) {
        stopping_ = {ExecutionOutcome::kLeaseLost,
                     "the motion lease was lost (timeout or "
                     "returned)"};
      } else if (silent_s > config_.link_timeout_s) {
        stopping_ = {ExecutionOutcome::kLinkLost, "no client message for " + Fixed(silent_s, 2) +
                                                      " s (link timeout " +
                                                      Fixed(config_.link_timeout_s, 2) + " s)"};
      } else if (fault_) {
        std::string why;
        for (const DriverHealth& h : health_) {
          if (!h.ok()) why = h.Describe();
        }
        stopping_ = {ExecutionOutcome::kSensorFault, "stale sensor data: " + why};
      } else if (t - exec_t_start_ >
                 config_.timeout_factor * job_.path.length_m() /
                         std::max(1e-3, config_.follower.controller.max_speed_mps) +
                     config_.timeout_margin_s) {
        stopping_ = {ExecutionOutcome::kTimeout,
                     "the segment took longer than " + Fixed(t - exec_t_start_, 1) + " s"};
      }
    }

    // 2. The command for (t, t + dt].
    DriveCommandSpeeds command;
    if (e && !stopping_ && !finished_at_s_ && !estop_.load()) {
      const guidance::FollowerCommand fc =
          follower_->Step(ToPose2(odometry_.Estimate().T_map_base), t);
      command = {fc.v_mps, fc.omega_radps};
      snapshot_.progress_m = fc.progress_m;
      snapshot_.cross_track_m = fc.cross_track_m;
      snapshot_.rho_m = fc.control.error.rho_m;
      snapshot_.alpha_rad = fc.control.error.alpha_rad;
      snapshot_.beta_rad = fc.control.error.beta_rad;
      exec_max_cross_ = std::max(exec_max_cross_, std::abs(fc.cross_track_m));
      if (fc.finished) {
        finished_at_s_ = t;
        command = {};
      }
      std::lock_guard elock(e->mutex_);
      e->progress_.final_approach = fc.final_approach;
    }
    command_ = command;
    const Status sent = drivers_.drive->Command(command_, t);
    if (!sent.ok() && e && !stopping_) {
      stopping_ = {ExecutionOutcome::kDriveError, "drive: " + sent.error().message};
    }

    // 3. The clock moves the simulated world, if any (the drive holds the command just sent);
    //    then the sensors are read at t + dt.
    if (drivers_.world != nullptr) {
      const Status moved = drivers_.world->Advance(dt);
      if (!moved.ok()) {
        command_ = {};
        (void)drivers_.drive->Command(command_, t);
        if (e && !stopping_) stopping_ = {ExecutionOutcome::kDriveError, moved.error().message};
      }
    }
    t_s_ = t + dt;
    ++step_;
    const double now = t_s_;
    const auto wheels = drivers_.wheels->Poll(now);
    const auto imu = drivers_.imu->Poll(now);
    const auto compass = drivers_.compass->Poll(now);
    for (const auto& w : wheels) {
      if (odometry_.initialized()) odometry_.AddWheels(w);
      snapshot_.v_measured_mps = w.v_mps;
      snapshot_.omega_measured_radps = w.omega_radps;
    }
    for (const auto& raw : imu) {
      const estimation::ImuReading m = imu_to_base_.Apply(raw);
      if (!odometry_.initialized()) {
        odometry_.Initialize(m.t_s, Eigen::Vector3d(T_start_.translation()), m.accel_mps2,
                             YawOf(T_start_));
        continue;
      }
      odometry_.AddImu(m);
    }
    if (odometry_.initialized()) {
      for (const auto& c : compass) odometry_.AddCompass(c);
    }

    // 4. Health: a driver not OK (after its start-up) is a fault; all OK for fault_clear_s
    // clears it.
    health_ = {drivers_.imu->Health(now), drivers_.wheels->Health(now),
               drivers_.compass->Health(now), drivers_.drive->Health(now)};
    std::string bad;
    bool starting = false;
    for (const DriverHealth& h : health_) {
      if (h.status == DriverStatus::kStarting) starting = true;
      if (!h.ok() && h.status != DriverStatus::kStarting && bad.empty()) bad = h.Describe();
    }
    if (!bad.empty()) {
      healthy_since_s_ = now;
      if (!fault_) {
        fault_ = true;
        if (fault_listener_) after.push_back([l = fault_listener_, bad] { l(bad); });
      }
    } else if (fault_ && !starting && now - healthy_since_s_ >= config_.fault_clear_s) {
      fault_ = false;
      if (fault_listener_) after.push_back([l = fault_listener_] { l(std::nullopt); });
    }

    // 5. Snapshot and the execution's progress / end.
    snapshot_.t_s = now;
    snapshot_.wall = wall_now;
    snapshot_.steps = step_;
    snapshot_.initialized = odometry_.initialized();
    if (odometry_.initialized()) snapshot_.estimate = odometry_.Estimate();
    if (drivers_.world != nullptr) {
      snapshot_.T_map_base_true = drivers_.world->T_map_base_true();
      snapshot_.odometer_m = drivers_.world->odometer_m();
    } else {
      snapshot_.odometer_m = odometry_.stats().distance_m;
    }
    snapshot_.v_commanded_mps = command_.v_mps;
    snapshot_.omega_commanded_radps = command_.omega_radps;
    snapshot_.estop_latched = estop_.load();
    snapshot_.driving = e != nullptr;
    snapshot_.plan_id = e ? e->plan_id() : 0;
    snapshot_.segment_index = e ? e->segment_index() : -1;
    snapshot_.segment_length_m = e ? job_.path.length_m() : 0.0;
    if (!e) {
      snapshot_.progress_m = snapshot_.cross_track_m = 0.0;
      snapshot_.rho_m = snapshot_.alpha_rad = snapshot_.beta_rad = 0.0;
    }
    if (e) {
      ++exec_steps_;
      {
        std::lock_guard elock(e->mutex_);
        ExecutionProgress& p = e->progress_;
        p.t_s = now;
        p.progress_m = snapshot_.progress_m;
        p.cross_track_m = snapshot_.cross_track_m;
        p.T_map_base_estimated = snapshot_.estimate.T_map_base;
        p.T_map_base_true = snapshot_.T_map_base_true;
        p.v_commanded_mps = command_.v_mps;
        p.omega_commanded_radps = command_.omega_radps;
      }
      if (stopping_) {
        if (!stopping_since_s_) stopping_since_s_ = now;
        if (now - *stopping_since_s_ >= config_.stop_settle_s) {
          finished_result = Finish(stopping_->first, stopping_->second);
          finished = e;
        }
      } else if (finished_at_s_ && now - *finished_at_s_ >= config_.settle_s) {
        finished_result =
            Finish(ExecutionOutcome::kReached,
                   "reached the segment's end (" +
                       Fixed(snapshot_.estimate.T_map_base.translation().head<2>().x(), 2) + ", " +
                       Fixed(snapshot_.estimate.T_map_base.translation().head<2>().y(), 2) + ")");
        finished = e;
      }
    }
    if (finished && done_listener_) {
      after.push_back(
          [l = done_listener_, finished, &finished_result] { l(*finished, finished_result); });
    }
    if (step_listener_ && config_.lockstep) {
      after.insert(after.begin(),
                   [l = step_listener_, snap = snapshot_] { l(snap, /*idle=*/false); });
    }
  }
  for (auto& f : after) f();
  if (finished) {
    // Watchers see the result only once the listener (plan book, state machine) has run.
    {
      std::lock_guard elock(finished->mutex_);
      finished->result_ = finished_result;
    }
    finished->done_cv_.notify_all();
  }
}

}  // namespace terramesh::rover
