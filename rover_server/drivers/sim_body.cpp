#include "rover_server/drivers/sim_body.hpp"

namespace terramesh::rover {
namespace {

uint64_t SubSeed(uint64_t seed, uint64_t stream) {
  // SplitMix64 of (seed, stream): independent streams per random process.
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

template <class T>
void PushBounded(std::vector<T>& queue, const T& value, size_t max) {
  if (queue.size() >= max) queue.erase(queue.begin());
  queue.push_back(value);
}

}  // namespace

SimBody::SimBody(const SimBodyConfig& config, sim::RoverModel model, uint64_t seed)
    : config_(config),
      model_(std::move(model)),
      imu_(config.imu, SubSeed(seed, 1)),
      wheels_(config.wheels, SubSeed(seed, 2)),
      compass_(config.compass, SubSeed(seed, 3)) {}

Result<std::unique_ptr<SimBody>> SimBody::Create(const sim::Ground& ground,
                                                 const SimBodyConfig& config, double x_m,
                                                 double y_m, double yaw_rad, uint64_t seed) {
  TM_RETURN_IF_ERROR(config.imu.Validate());
  TM_RETURN_IF_ERROR(config.wheels.Validate());
  TM_RETURN_IF_ERROR(config.compass.Validate());
  auto model = sim::RoverModel::Create(ground, config.rover, x_m, y_m, yaw_rad, SubSeed(seed, 0));
  if (!model.ok()) return model.error();
  return std::unique_ptr<SimBody>(new SimBody(config, std::move(model).value(), seed));
}

void SimBody::SetCommand(const DriveCommandSpeeds& command) {
  std::lock_guard lock(mutex_);
  command_ = command;
}

Status SimBody::Step(double dt_s) {
  std::lock_guard lock(mutex_);
  TM_RETURN_IF_ERROR(model_.Step(sim::DriveCommand{command_.v_mps, command_.omega_radps}, dt_s));
  const sim::RoverState& s = model_.state();
  const double t = s.t_s;
  const SimSensorFaults& f = config_.faults;
  if (s.distance_m < f.wheels_silent_after_m && t + 1e-9 >= next_wheel_t_) {
    const sim::WheelSample w = wheels_.Measure(t, s.left_wheel_mps, s.right_wheel_mps);
    PushBounded(wheel_queue_, estimation::WheelReading{w.t_s, w.v_mps, w.omega_radps},
                config_.max_queued);
    next_wheel_t_ = t + 1.0 / config_.wheels.rate_hz;
  }
  Eigen::Vector3d omega = s.omega_body_radps;
  Eigen::Vector3d f_imu = s.specific_force_body_mps2;
  if (!config_.t_base_imu_m.isZero(0.0) ||
      config_.q_base_imu.coeffs() != Eigen::Quaterniond::Identity().coeffs()) {
    const Eigen::Matrix3d Rt = config_.q_base_imu.toRotationMatrix().transpose();
    const Eigen::Vector3d& r = config_.t_base_imu_m;
    const Eigen::Vector3d alpha = (omega - last_omega_body_) / dt_s;
    f_imu = Rt * (f_imu + omega.cross(omega.cross(r)) + alpha.cross(r));
    omega = Rt * omega;
  }
  last_omega_body_ = s.omega_body_radps;
  const sim::ImuSample m = imu_.Measure(t, omega, f_imu, dt_s);
  if (s.distance_m < f.imu_silent_after_m) {
    PushBounded(imu_queue_, estimation::ImuReading{m.t_s, m.gyro_radps, m.accel_mps2},
                config_.max_queued);
  }
  if (s.distance_m < f.compass_silent_after_m && t + 1e-9 >= next_compass_t_) {
    const sim::CompassSample c =
        compass_.Measure(t, s.yaw_rad, s.motors_running, t - last_compass_t_);
    last_compass_t_ = t;
    PushBounded(compass_queue_, estimation::CompassReading{c.t_s, c.heading_rad},
                config_.max_queued);
    next_compass_t_ = t + 1.0 / config_.compass.rate_hz;
  }
  return Status::Ok();
}

double SimBody::t_s() const {
  std::lock_guard lock(mutex_);
  return model_.state().t_s;
}

Pose3 SimBody::T_map_base() const {
  std::lock_guard lock(mutex_);
  return model_.state().T_map_base;
}

sim::RoverState SimBody::state() const {
  std::lock_guard lock(mutex_);
  return model_.state();
}

double SimBody::odometer_m() const {
  std::lock_guard lock(mutex_);
  return model_.state().distance_m;
}

std::vector<estimation::ImuReading> SimBody::TakeImu() {
  std::lock_guard lock(mutex_);
  return std::exchange(imu_queue_, {});
}

std::vector<estimation::WheelReading> SimBody::TakeWheels() {
  std::lock_guard lock(mutex_);
  return std::exchange(wheel_queue_, {});
}

std::vector<estimation::CompassReading> SimBody::TakeCompass() {
  std::lock_guard lock(mutex_);
  return std::exchange(compass_queue_, {});
}

DriverHealth PolledHealth(const char* name, const std::string& device, double last_t_s,
                          double now_s, double timeout_s, int64_t good) {
  DriverHealth h;
  h.name = name;
  h.device = device;
  h.timeout_s = timeout_s;
  h.good_frames = good;
  h.age_s = last_t_s < 0.0 ? now_s : now_s - last_t_s;
  if (last_t_s < 0.0) {
    h.status = h.age_s > timeout_s ? DriverStatus::kTimeout : DriverStatus::kStarting;
  } else {
    h.status = h.age_s > timeout_s ? DriverStatus::kTimeout : DriverStatus::kOk;
  }
  return h;
}

std::vector<estimation::ImuReading> SimImuDriver::Poll(double /*now_s*/) {
  auto out = body_.TakeImu();
  if (!out.empty()) last_t_ = out.back().t_s;
  good_ += static_cast<int64_t>(out.size());
  return out;
}

DriverHealth SimImuDriver::Health(double now_s) const {
  return PolledHealth("imu", "sim " + body_.config().imu.name, last_t_, now_s, timeout_s_, good_);
}

std::vector<estimation::WheelReading> SimWheelDriver::Poll(double /*now_s*/) {
  auto out = body_.TakeWheels();
  if (!out.empty()) last_t_ = out.back().t_s;
  good_ += static_cast<int64_t>(out.size());
  return out;
}

DriverHealth SimWheelDriver::Health(double now_s) const {
  return PolledHealth("wheels", "sim encoders", last_t_, now_s, timeout_s_, good_);
}

std::vector<estimation::CompassReading> SimCompassDriver::Poll(double /*now_s*/) {
  auto out = body_.TakeCompass();
  if (!out.empty()) last_t_ = out.back().t_s;
  good_ += static_cast<int64_t>(out.size());
  return out;
}

DriverHealth SimCompassDriver::Health(double now_s) const {
  return PolledHealth("compass", "sim TCM2", last_t_, now_s, timeout_s_, good_);
}

Status SimDrive::Command(const DriveCommandSpeeds& command, double /*now_s*/) {
  body_.SetCommand(command);
  return Status::Ok();
}

DriverHealth SimDrive::Health(double /*now_s*/) const {
  DriverHealth h;
  h.name = "drive";
  h.device = "sim skid-steer";
  h.status = DriverStatus::kOk;
  return h;
}

}  // namespace terramesh::rover
