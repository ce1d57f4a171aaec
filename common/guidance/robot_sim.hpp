// The simulator configured by a robot file (docs/robots/README.md): the sensor models of
// common/sim from RobotConfig, and a simulated drive recorded as a robot's log (the IMU in its own
// frame through the mounting, the wheel odometry as nav_msgs/Odometry), so a simulated drive goes
// through the same import, estimation and evaluation code as a real robot's bag. Target
// tm_guidance_sim.
#pragma once

#include <cstdint>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"
#include "common/estimation/imu_log.hpp"
#include "common/estimation/robot_config.hpp"
#include "common/sim/compass_model.hpp"
#include "common/sim/ground.hpp"
#include "common/sim/imu_model.hpp"
#include "common/sim/rover_model.hpp"
#include "common/sim/wheel_odometry_model.hpp"

namespace terramesh::guidance {

// RobotConfig{} gives exactly the simulator's presets (the IMU300, the default wheel, slip and
// compass models): robot_sim_test checks it field by field.
sim::ImuConfig SimImuFor(const estimation::RobotConfig& robot);
sim::WheelOdometryConfig SimWheelsFor(const estimation::RobotConfig& robot);
sim::CompassConfig SimCompassFor(const estimation::RobotConfig& robot);
sim::SlipConfig SimSlipFor(const estimation::RobotConfig& robot);

// What an IMU mounted at T_base_imu reads from the base frame's truth (the inverse of
// estimation::ToBaseFrame): ω_i = Rᵀ ω_b, f_i = Rᵀ (f_b + ω_b × (ω_b × r) + α_b × r).
void BaseTruthToImu(const estimation::SensorMounting& mounting, const Eigen::Vector3d& omega_b,
                    const Eigen::Vector3d& f_b, const Eigen::Vector3d& alpha_b,
                    Eigen::Vector3d& omega_imu, Eigen::Vector3d& f_imu);

struct DriveCommandSpan {
  double duration_s = 1.0;
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

struct SimDriveConfig {
  sim::RoverConfig rover;  // its slip is replaced by SimSlipFor(robot)
  double start_x_m = 0.0, start_y_m = 0.0, start_yaw_rad = 0.0;
  std::vector<DriveCommandSpan> commands;
  // The log starts at this time of the drive (> 0 with a command running: a start while moving).
  double record_from_s = 0.0;
  double step_hz = 200.0;  // the rover model's step; sensors sample at their rates
  int64_t epoch_ns = 1'700'000'000'000'000'000;  // the stamps' origin (a Unix-like clock)
  std::string imu_frame = "imu_link";
};

struct SimDriveLog {
  RobotLog log;
  // The base's true pose at each IMU sample, t_s from the log's first IMU stamp.
  std::vector<estimation::TrackPoint> truth;
  double distance_m = 0.0;  // true, over the recorded part
};

// The drive on `ground` with the robot's sensors; deterministic for a seed.
Result<SimDriveLog> SimulateDriveLog(const sim::Ground& ground,
                                     const estimation::RobotConfig& robot,
                                     const SimDriveConfig& config, uint64_t seed);

}  // namespace terramesh::guidance
