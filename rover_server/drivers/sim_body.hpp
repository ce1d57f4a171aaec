// The simulated rover body behind the sim drivers (docs/api.md, "Drivers"): a sim::RoverModel
// driving on a sim::Ground, with the IMU, wheel-encoder and compass models of common/sim reading
// it. The control loop steps it once per control period (rover time) with the drive command it
// holds; the sim drivers hand out the readings it produced. Faults for tests: a sensor falls
// silent once the rover has driven a given distance. Thread-safe (the truth is read by other
// threads: scans, status).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/estimation/sensor_readings.hpp"
#include "common/sim/compass_model.hpp"
#include "common/sim/ground.hpp"
#include "common/sim/imu_model.hpp"
#include "common/sim/rover_model.hpp"
#include "common/sim/wheel_odometry_model.hpp"
#include "rover_server/drivers/sensors.hpp"

namespace terramesh::rover {

struct SimSensorFaults {
  // The sensor stops answering once the rover's odometer (true distance) passes this, metres.
  double imu_silent_after_m = std::numeric_limits<double>::infinity();
  double wheels_silent_after_m = std::numeric_limits<double>::infinity();
  double compass_silent_after_m = std::numeric_limits<double>::infinity();
};

struct SimBodyConfig {
  sim::RoverConfig rover;
  sim::ImuConfig imu = sim::MakeImuPreset(sim::ImuPreset::kCrossbowImu300);  // sampled every step
  sim::WheelOdometryConfig wheels;                                           // at wheels.rate_hz
  // Where the IMU sits on the chassis (T_base_imu, the robot file's imu.mounting): it reads
  // ω_i = Rᵀ ω_b and f_i = Rᵀ (f_b + ω_b × (ω_b × r) + α_b × r). Identity by default.
  Eigen::Quaterniond q_base_imu = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_base_imu_m = Eigen::Vector3d::Zero();
  sim::CompassConfig compass;  // at compass.rate_hz
  SimSensorFaults faults;
  // Readings kept for the drivers at most (older ones are dropped: a driver nobody polls).
  size_t max_queued = 4096;
};

class SimBody {
 public:
  // The rover at (x, y, yaw) on the ground; `seed` seeds slip, IMU, wheels and compass.
  static Result<std::unique_ptr<SimBody>> Create(const sim::Ground& ground,
                                                 const SimBodyConfig& config, double x_m,
                                                 double y_m, double yaw_rad, uint64_t seed);

  void SetCommand(const DriveCommandSpeeds& command);
  // Advances by dt_s under the held command and samples the sensors. On error (driven off the
  // ground) nothing moves.
  Status Step(double dt_s);

  double t_s() const;
  Pose3 T_map_base() const;
  sim::RoverState state() const;
  double odometer_m() const;

  std::vector<estimation::ImuReading> TakeImu();
  std::vector<estimation::WheelReading> TakeWheels();
  std::vector<estimation::CompassReading> TakeCompass();
  const SimBodyConfig& config() const { return config_; }

 private:
  SimBody(const SimBodyConfig& config, sim::RoverModel model, uint64_t seed);

  const SimBodyConfig config_;
  mutable std::mutex mutex_;
  sim::RoverModel model_;
  sim::ImuModel imu_;
  sim::WheelOdometryModel wheels_;
  sim::CompassModel compass_;
  DriveCommandSpeeds command_;
  Eigen::Vector3d last_omega_body_ = Eigen::Vector3d::Zero();
  double next_wheel_t_ = 0.0, next_compass_t_ = 0.0, last_compass_t_ = 0.0;
  std::vector<estimation::ImuReading> imu_queue_;
  std::vector<estimation::WheelReading> wheel_queue_;
  std::vector<estimation::CompassReading> compass_queue_;
};

// The sim drivers over a SimBody (which must outlive them). Stale: no reading for timeout_s of
// rover time.
class SimImuDriver final : public ImuDriver {
 public:
  SimImuDriver(SimBody& body, double timeout_s) : body_(body), timeout_s_(timeout_s) {}
  std::vector<estimation::ImuReading> Poll(double now_s) override;
  DriverHealth Health(double now_s) const override;

 private:
  SimBody& body_;
  const double timeout_s_;
  double last_t_ = -1.0;
  int64_t good_ = 0;
};

class SimWheelDriver final : public WheelOdometryDriver {
 public:
  SimWheelDriver(SimBody& body, double timeout_s) : body_(body), timeout_s_(timeout_s) {}
  std::vector<estimation::WheelReading> Poll(double now_s) override;
  DriverHealth Health(double now_s) const override;

 private:
  SimBody& body_;
  const double timeout_s_;
  double last_t_ = -1.0;
  int64_t good_ = 0;
};

class SimCompassDriver final : public CompassDriver {
 public:
  SimCompassDriver(SimBody& body, double timeout_s) : body_(body), timeout_s_(timeout_s) {}
  std::vector<estimation::CompassReading> Poll(double now_s) override;
  DriverHealth Health(double now_s) const override;

 private:
  SimBody& body_;
  const double timeout_s_;
  double last_t_ = -1.0;
  int64_t good_ = 0;
};

class SimDrive final : public DriveActuator {
 public:
  explicit SimDrive(SimBody& body) : body_(body) {}
  Status Command(const DriveCommandSpeeds& command, double now_s) override;
  DriverHealth Health(double now_s) const override;

 private:
  SimBody& body_;
};

// Health of a polled sensor from the time of its last reading (-1: none yet).
DriverHealth PolledHealth(const char* name, const std::string& device, double last_t_s,
                          double now_s, double timeout_s, int64_t good);

}  // namespace terramesh::rover
