#include "common/guidance/robot_sim.hpp"

#include <cmath>
#include <optional>

#include "common/core/pose.hpp"

namespace terramesh::guidance {
namespace {

sim::InertialSensorErrors Errors(const estimation::InertialErrorModel& e) {
  sim::InertialSensorErrors s;
  s.noise_density = e.noise_density;
  s.turn_on_bias_sigma = e.turn_on_bias_sigma;
  s.bias_instability_sigma = e.bias_instability_sigma;
  s.bias_instability_tau_s = e.bias_instability_tau_s;
  s.bias_random_walk = e.bias_random_walk;
  s.bias_ramp_sigma = e.bias_ramp_sigma;
  s.scale_factor_sigma = e.scale_factor_sigma;
  s.misalignment_sigma_rad = e.misalignment_sigma_rad;
  return s;
}

uint64_t SubSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Covariance3 Diag3(double v) {
  Covariance3 c{};
  c[0] = c[4] = c[8] = v;
  return c;
}

}  // namespace

sim::ImuConfig SimImuFor(const estimation::RobotConfig& robot) {
  sim::ImuConfig c;
  c.name = robot.name == "sim" ? "imu300" : robot.name;
  c.rate_hz = robot.imu.rate_hz;
  c.gravity_mps2 = robot.imu.gravity_mps2;
  c.gyro = Errors(robot.imu.gyro);
  c.accel = Errors(robot.imu.accel);
  return c;
}

sim::WheelOdometryConfig SimWheelsFor(const estimation::RobotConfig& robot) {
  sim::WheelOdometryConfig w;
  w.track_width_m = robot.wheels.track_width_m;
  w.speed_noise_mps = robot.wheels.speed_noise_mps;
  w.scale_error_sigma = robot.wheels.scale_error_sigma;
  w.rate_hz = robot.wheels.rate_hz;
  return w;
}

sim::CompassConfig SimCompassFor(const estimation::RobotConfig& robot) {
  sim::CompassConfig c;
  c.noise_sigma_rad = robot.heading.noise_sigma_rad;
  c.bias_sigma_rad = robot.heading.bias_sigma_rad;
  c.motor_disturbance_sigma_rad = robot.heading.motor_disturbance_sigma_rad;
  c.motor_disturbance_tau_s = robot.heading.motor_disturbance_tau_s;
  c.rate_hz = robot.heading.rate_hz;
  return c;
}

sim::SlipConfig SimSlipFor(const estimation::RobotConfig& robot) {
  const estimation::SlipSpec& s = robot.wheels.slip;
  sim::SlipConfig c;
  c.slip_flat = s.slip_flat;
  c.slip_per_grade = s.slip_per_grade;
  c.slip_per_roughness_m = s.slip_per_roughness_m;
  c.slip_noise_sigma = s.slip_noise_sigma;
  c.slip_noise_tau_s = s.slip_noise_tau_s;
  c.lateral_slide_gain = s.lateral_slide_gain;
  c.skid_factor = s.skid_factor;
  c.yaw_noise_sigma = s.yaw_noise_sigma;
  c.max_slip = s.max_slip;
  return c;
}

void BaseTruthToImu(const estimation::SensorMounting& m, const Eigen::Vector3d& omega_b,
                    const Eigen::Vector3d& f_b, const Eigen::Vector3d& alpha_b,
                    Eigen::Vector3d& omega_imu, Eigen::Vector3d& f_imu) {
  const Eigen::Matrix3d Rt = m.q_base_sensor.toRotationMatrix().transpose();
  const Eigen::Vector3d& r = m.t_base_sensor_m;
  omega_imu = Rt * omega_b;
  f_imu = Rt * (f_b + omega_b.cross(omega_b.cross(r)) + alpha_b.cross(r));
}

Result<SimDriveLog> SimulateDriveLog(const sim::Ground& ground,
                                     const estimation::RobotConfig& robot,
                                     const SimDriveConfig& config, uint64_t seed) {
  TM_RETURN_IF_ERROR(robot.Validate());
  if (!(config.step_hz > 0.0) || config.commands.empty()) {
    return InvalidArgument("SimDriveConfig: step_hz must be > 0 and commands not empty");
  }
  sim::RoverConfig rc = config.rover;
  rc.slip = SimSlipFor(robot);
  rc.gravity_mps2 = robot.imu.gravity_mps2;
  auto rover_or = sim::RoverModel::Create(ground, rc, config.start_x_m, config.start_y_m,
                                          config.start_yaw_rad, SubSeed(seed, 0));
  if (!rover_or.ok()) return rover_or.error();
  sim::RoverModel rover = std::move(rover_or).value();
  sim::ImuConfig imu_config = SimImuFor(robot);
  sim::ImuModel imu(imu_config, SubSeed(seed, 1));
  sim::WheelOdometryModel wheels(SimWheelsFor(robot), SubSeed(seed, 2));

  double total_s = 0.0;
  for (const DriveCommandSpan& c : config.commands) total_s += c.duration_s;
  const double dt = 1.0 / config.step_hz;
  const int64_t steps = std::llround(total_s * config.step_hz);
  const int64_t imu_every = std::max<int64_t>(1, std::llround(config.step_hz / imu_config.rate_hz));
  const int64_t wheel_every =
      std::max<int64_t>(1, std::llround(config.step_hz / robot.wheels.rate_hz));
  const double imu_dt = static_cast<double>(imu_every) * dt;

  SimDriveLog out;
  out.log.source = "simulated drive";
  out.log.format = "ros1";
  Eigen::Vector3d omega_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_prev = Eigen::Vector3d::Zero();
  int64_t in_window = 0;
  size_t span = 0;
  double span_end = config.commands.front().duration_s;
  double distance_at_start = 0.0;
  bool started = false;
  double odo_x = 0.0, odo_y = 0.0, odo_yaw = 0.0, odo_v = 0.0, odo_w = 0.0, odo_t = 0.0;
  std::optional<int64_t> t0_ns;
  for (int64_t k = 0; k < steps; ++k) {
    const double t_now = static_cast<double>(k) * dt;
    while (span + 1 < config.commands.size() && t_now >= span_end) {
      ++span;
      span_end += config.commands[span].duration_s;
    }
    sim::DriveCommand cmd{config.commands[span].v_mps, config.commands[span].omega_radps};
    TM_RETURN_IF_ERROR(rover.Step(cmd, dt));
    const sim::RoverState& s = rover.state();
    const double t = static_cast<double>(k + 1) * dt;
    const Eigen::Vector3d alpha = (s.omega_body_radps - omega_prev) / dt;
    omega_prev = s.omega_body_radps;
    Eigen::Vector3d w_i, f_i;
    BaseTruthToImu(robot.imu.mounting, s.omega_body_radps, s.specific_force_body_mps2, alpha, w_i,
                   f_i);
    omega_sum += w_i;
    f_sum += f_i;
    ++in_window;
    const bool recording = t >= config.record_from_s - 1e-12;
    if (recording && !started) {
      started = true;
      distance_at_start = s.distance_m;
    }
    const int64_t stamp_ns = config.epoch_ns + std::llround(t * 1e9);
    if ((k + 1) % imu_every == 0) {
      const sim::ImuSample m = imu.Measure(t, omega_sum / static_cast<double>(in_window),
                                           f_sum / static_cast<double>(in_window), imu_dt);
      omega_sum.setZero();
      f_sum.setZero();
      in_window = 0;
      if (recording) {
        if (!t0_ns) t0_ns = stamp_ns;
        ImuMessage msg;
        msg.header = MessageStamp{stamp_ns, stamp_ns, config.imu_frame};
        msg.orientation_covariance[0] = -1.0;  // no orientation output
        msg.angular_velocity_radps = m.gyro_radps;
        msg.angular_velocity_covariance =
            Diag3(std::pow(robot.imu.gyro.noise_density, 2) * imu_config.rate_hz);
        msg.linear_acceleration_mps2 = m.accel_mps2;
        msg.linear_acceleration_covariance =
            Diag3(std::pow(robot.imu.accel.noise_density, 2) * imu_config.rate_hz);
        out.log.imu.push_back(msg);
        estimation::TrackPoint p;
        p.t_s = static_cast<double>(stamp_ns - *t0_ns) * 1e-9;
        p.p_m = s.T_map_base.translation();
        p.q = Eigen::Quaterniond(s.T_map_base.linear());
        out.truth.push_back(p);
      }
    }
    if ((k + 1) % wheel_every == 0) {
      const sim::WheelSample w = wheels.Measure(t, s.left_wheel_mps, s.right_wheel_mps);
      const double wdt = t - odo_t;
      odo_x += odo_v * std::cos(odo_yaw + 0.5 * odo_w * wdt) * wdt;
      odo_y += odo_v * std::sin(odo_yaw + 0.5 * odo_w * wdt) * wdt;
      odo_yaw = WrapAngle(odo_yaw + odo_w * wdt);
      odo_t = t;
      odo_v = w.v_mps;
      odo_w = w.omega_radps;
      if (recording) {
        OdometryMessage msg;
        msg.header = MessageStamp{stamp_ns, stamp_ns, "odom"};
        msg.child_frame_id = robot.base_frame;
        msg.position_m = Eigen::Vector3d(odo_x, odo_y, 0.0);
        msg.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(odo_yaw, Eigen::Vector3d::UnitZ()));
        msg.linear_mps = Eigen::Vector3d(w.v_mps, 0.0, 0.0);
        msg.angular_radps = Eigen::Vector3d(0.0, 0.0, w.omega_radps);
        msg.twist_covariance[0] = std::pow(robot.wheels.speed_noise_mps, 2);
        msg.twist_covariance[35] =
            std::pow(2.0 * robot.wheels.speed_noise_mps / robot.wheels.track_width_m, 2);
        out.log.wheel_odometry.push_back(msg);
      }
    }
  }
  out.distance_m = rover.state().distance_m - distance_at_start;
  // The topics, as an importer would count them.
  const auto topic = [](const std::string& name, const std::string& type, const std::string& role,
                        int64_t n, int64_t first, int64_t last, const std::string& frame) {
    LogTopic t;
    t.topic = name;
    t.message_type = type;
    t.role = role;
    t.messages = t.imported = n;
    t.first_stamp_ns = first;
    t.last_stamp_ns = last;
    t.frame_ids = {frame};
    return t;
  };
  if (!out.log.imu.empty()) {
    out.log.topics.push_back(topic(
        "/imu/data", "sensor_msgs/Imu", "imu", static_cast<int64_t>(out.log.imu.size()),
        out.log.imu.front().header.stamp_ns, out.log.imu.back().header.stamp_ns, config.imu_frame));
  }
  if (!out.log.wheel_odometry.empty()) {
    out.log.topics.push_back(topic("/wheel_odom", "nav_msgs/Odometry", "wheel_odometry",
                                   static_cast<int64_t>(out.log.wheel_odometry.size()),
                                   out.log.wheel_odometry.front().header.stamp_ns,
                                   out.log.wheel_odometry.back().header.stamp_ns, "odom"));
  }
  return out;
}

}  // namespace terramesh::guidance
