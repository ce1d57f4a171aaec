// The estimator over a robot's recorded (or simulated) sensor streams, configured by its robot
// file (docs/estimation.md §7): IMU readings in the IMU's own frame are brought to the base frame
// through the mounting (rotation and lever arm); the initial attitude comes from the still period
// the log starts with (or the IMU's orientation, or is given); wheels drive the position along the
// body x axis (the non-holonomic constraint), gravity corrects roll and pitch, heading comes from
// the configured source, GPS optionally fixes the position. Every gate is counted and every window
// kept, so a report can say why the estimate drifted.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/core/error.hpp"
#include "common/estimation/odometry3d.hpp"
#include "common/estimation/robot_config.hpp"
#include "common/estimation/sensor_readings.hpp"

namespace terramesh::estimation {

// Times are seconds from the log's origin (the first IMU stamp for imported logs).
struct ImuInput {
  double t_s = 0.0;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  // IMU frame
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, IMU frame
  std::optional<Eigen::Quaterniond> q_world_imu;         // the IMU's own orientation output
};

struct HeadingInput {
  double t_s = 0.0;
  double heading_rad = 0.0;  // map yaw of the base x axis
};

struct PositionInput {
  double t_s = 0.0;
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();  // of the antenna; map = local ENU
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(std::nan(""));  // NaN: unknown
};

struct SensorStreams {
  std::vector<ImuInput> imu;          // times increasing
  std::vector<WheelReading> wheels;   // base frame, times increasing
  std::vector<HeadingInput> compass;  // an external heading sensor
  std::vector<PositionInput> gps;     // fixes in the local ENU frame
};

// The base-frame reading of an IMU mounted at T_base_imu: ω_b = R ω_i and
// f_b = R f_i − ω_b × (ω_b × r) − α_b × r (the lever arm's centripetal and tangential terms),
// with α_b the angular acceleration (docs/estimation.md §7, eq. M1).
ImuReading ToBaseFrame(const ImuInput& in, const SensorMounting& mounting,
                       const Eigen::Vector3d& alpha_base_radps2);

// Brings a mounted IMU's readings to the base frame one at a time (the rover's control loop and
// EstimateTrack): eq. M1 with α the least-squares slope of the base-frame rate over the last
// alpha_window_s (a backward window: α lags by half of it). Identity mountings pass through.
class ImuToBase {
 public:
  explicit ImuToBase(const SensorMounting& mounting, double alpha_window_s = 0.1);
  ImuReading Apply(const ImuInput& in);
  ImuReading Apply(const ImuReading& in_imu_frame);
  const SensorMounting& mounting() const { return mounting_; }

 private:
  SensorMounting mounting_;
  double window_s_;
  bool identity_;
  std::deque<std::pair<double, Eigen::Vector3d>> rates_;
};

struct GateWindow {
  std::string kind;  // "gravity_gated", "stopped"
  double start_s = 0.0;
  double end_s = 0.0;
  int64_t samples = 0;
};

struct TrackRow {
  double t_s = 0.0;
  Eigen::Quaterniond q_map_base = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_sigma_m = Eigen::Vector3d::Zero();
  double yaw_sigma_rad = 0.0;
  // What the sample did: 0 applied, 1 gated by the norm, 2 gated by the innovation,
  // 3 suspended (a disturbance window), 4 not attempted (gravity off or the first sample).
  uint8_t gravity = 4;
  bool in_disturbance = false;  // inside a detected window (acted on or not)
  bool stopped = false;
  Eigen::Vector2d wheel_only_xy = Eigen::Vector2d::Zero();      // (v, ω) dead reckoning
  Eigen::Vector2d dead_reckoning_xy = Eigen::Vector2d::Zero();  // wheel speed + gyro yaw rate
};

struct TrackEstimate {
  std::vector<TrackRow> rows;  // one per IMU sample
  Odometry3DStats stats;
  std::vector<DisturbanceWindow> disturbance_windows;
  std::vector<GateWindow> gravity_gated_windows;  // runs of gated samples lasting >= 0.5 s
  std::vector<GateWindow> stopped_windows;
  // Initialisation.
  std::string initial_attitude_source;  // "still period", "first sample (moving)", ...
  double initial_still_s = 0.0;         // length of the still period used (0: none)
  Eigen::Vector3d initial_rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d initial_gyro_bias_radps = Eigen::Vector3d::Zero();
  double gravity_used_mps2 = 0.0;  // the still period's mean |f|, else the robot file's g
  std::string initial_yaw_source;
  // Heading and GPS.
  int64_t heading_readings = 0;
  int64_t heading_applied = 0;
  int64_t heading_skipped_rate = 0;
  int64_t heading_refused_policy = 0;  // refused by the policy (moving, or never)
  int64_t gps_readings = 0;
  EstimatedPose final_pose;
  double duration_s = 0.0;
};

Result<TrackEstimate> EstimateTrack(const SensorStreams& streams, const RobotConfig& robot);

}  // namespace terramesh::estimation
