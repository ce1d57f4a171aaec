// The rover's motion sensors and its drive as narrow interfaces (STYLE.md habit 3): simulated
// implementations over common/sim (sim_body.hpp) and serial devices over Boost.Asio
// (serial_imu.hpp, serial_compass.hpp). The control loop polls them once per control period with
// the rover time `now_s`; readings carry rover time in seconds. Each driver judges its own
// staleness (a simulated one in rover time, a real device in wall time) and reports it in
// Health(). docs/api.md, "Drivers".
#pragma once

#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/estimation/sensor_readings.hpp"
#include "rover_server/drivers/driver_health.hpp"

namespace terramesh::rover {

class ImuDriver {
 public:
  virtual ~ImuDriver() = default;
  // Readings received since the previous poll, oldest first, strictly increasing in t_s.
  virtual std::vector<estimation::ImuReading> Poll(double now_s) = 0;
  virtual DriverHealth Health(double now_s) const = 0;
};

class WheelOdometryDriver {
 public:
  virtual ~WheelOdometryDriver() = default;
  virtual std::vector<estimation::WheelReading> Poll(double now_s) = 0;
  virtual DriverHealth Health(double now_s) const = 0;
};

class CompassDriver {
 public:
  virtual ~CompassDriver() = default;
  virtual std::vector<estimation::CompassReading> Poll(double now_s) = 0;
  virtual DriverHealth Health(double now_s) const = 0;
};

struct DriveCommandSpeeds {
  double v_mps = 0.0;        // body x
  double omega_radps = 0.0;  // about body z
};

class DriveActuator {
 public:
  virtual ~DriveActuator() = default;
  // The command to hold from now on (until the next one).
  virtual Status Command(const DriveCommandSpeeds& command, double now_s) = 0;
  virtual DriverHealth Health(double now_s) const = 0;
};

// A simulated world, when there is one: what the simulated drivers sense and the drive moves. The
// control loop's clock advances it by one period before the drivers are read; the loop knows
// nothing else of it. Its pose is the truth telemetry reports beside the estimate.
class SimulatedWorld {
 public:
  virtual ~SimulatedWorld() = default;
  // Advances by dt_s of rover time under the drive's last command. On error (the rover driven
  // off the ground) nothing moves.
  virtual Status Advance(double dt_s) = 0;
  virtual Pose3 T_map_base_true() const = 0;
  virtual double odometer_m() const = 0;
};

}  // namespace terramesh::rover
