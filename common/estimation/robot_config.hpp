// A robot file (docs/robots/README.md): a robot's frames, sensor mountings, noise, rates, the
// topics its bags record them on and which inputs the estimator fuses. The simulated rover has
// one too (docs/robots/sim.yaml): RobotConfig's sensor defaults are the simulator's presets (the
// IMU300, the wheel-odometry, slip and compass models of common/sim), so the simulator and a real
// robot are configured, and estimated, by the same code. Parsed once at the boundary (yaml-cpp);
// every error names the file and the key.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/core/error.hpp"
#include "common/estimation/odometry3d.hpp"

namespace terramesh::estimation {

// T_base_sensor: the sensor's frame in the robot's base frame (x forward, y left, z up).
struct SensorMounting {
  Eigen::Quaterniond q_base_sensor = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_base_sensor_m = Eigen::Vector3d::Zero();  // lever arm
  // Take q and t from the bag's static transform base -> sensor frame instead (the import fails
  // with a message naming the frames when the bag has none).
  bool from_tf = false;

  bool IsIdentity() const;
  friend bool operator==(const SensorMounting& a, const SensorMounting& b);
};

// One triad's Allan-variance terms (common/sim ImuModel's model; IEEE Std 952). Units: gyro
// [rad/s/√Hz, rad/s, rad/s, s, rad/s/√s, rad/s², 1, rad]; accelerometer the same with m/s².
struct InertialErrorModel {
  double noise_density = 0.0;
  double turn_on_bias_sigma = 0.0;
  double bias_instability_sigma = 0.0;
  double bias_instability_tau_s = 300.0;
  double bias_random_walk = 0.0;
  double bias_ramp_sigma = 0.0;
  double scale_factor_sigma = 0.0;
  double misalignment_sigma_rad = 0.0;
  friend bool operator==(const InertialErrorModel&, const InertialErrorModel&) = default;
};

struct ImuSpec {
  std::string frame_id = "imu_link";  // its messages' frame (for mounting.from_tf)
  SensorMounting mounting;
  double rate_hz = 100.0;
  double gravity_mps2 = 9.80665;  // local g
  InertialErrorModel gyro = ImuSpec::Imu300Gyro();
  InertialErrorModel accel = ImuSpec::Imu300Accel();
  // Extra accelerometer scatter while driving (vibration), σ per sample, m/s²: widens the
  // disturbance detector's and the gravity update's noise (0: the white noise alone).
  double vibration_accel_sigma_mps2 = 0.0;

  static InertialErrorModel Imu300Gyro();
  static InertialErrorModel Imu300Accel();
  friend bool operator==(const ImuSpec& a, const ImuSpec& b);
};

// Slip of the wheels on the ground (common/sim SlipModel's terms; the simulator drives with them,
// the estimator takes slip_noise_sigma + slip_flat as the σ of the speed's relative error).
struct SlipSpec {
  double slip_flat = 0.01;
  double slip_per_grade = 0.1;
  double slip_per_roughness_m = 0.5;
  double slip_noise_sigma = 0.005;
  double slip_noise_tau_s = 2.0;
  double lateral_slide_gain = 0.05;
  double skid_factor = 1.3;
  double yaw_noise_sigma = 0.01;
  double max_slip = 0.9;
  friend bool operator==(const SlipSpec&, const SlipSpec&) = default;
};

enum class WheelSource {
  kOdometry,
  kTwist
};  // nav_msgs/Odometry twist | geometry_msgs/TwistStamped

struct WheelSpec {
  WheelSource source = WheelSource::kOdometry;
  double rate_hz = 50.0;
  double track_width_m = 0.6;
  double speed_noise_mps = 0.002;    // σ of each wheel speed reading
  double scale_error_sigma = 0.002;  // per-side wheel radius error, fraction
  double distance_noise_m2_per_m = 1.0e-4;
  double lateral_noise_m2_per_m = 1.0e-4;
  SlipSpec slip;
  friend bool operator==(const WheelSpec&, const WheelSpec&) = default;
};

// Where absolute heading comes from. kCompass: the simulator's compass or the CSV heading_rad
// column; kImuOrientation: the yaw of the IMU's own orientation output (sensor_msgs/Imu
// orientation, through the mounting).
enum class HeadingSource { kNone, kCompass, kImuOrientation };

struct HeadingSpec {
  HeadingSource source = HeadingSource::kCompass;
  double sigma_rad = 0.0175;  // per applied reading
  CompassPolicy policy = CompassPolicy::kStopped;
  double max_rate_hz = 0.0;  // apply at most this often (0: every reading)
  // The simulated compass (common/sim CompassModel).
  double noise_sigma_rad = 0.0087;
  double bias_sigma_rad = 0.0087;
  double motor_disturbance_sigma_rad = 0.1396;
  double motor_disturbance_tau_s = 3.0;
  double rate_hz = 10.0;
  friend bool operator==(const HeadingSpec&, const HeadingSpec&) = default;
};

struct GpsSpec {
  SensorMounting antenna;   // the antenna in the base frame (lever arm)
  bool fuse = false;        // a position input (else only a reference for `evaluate`)
  double sigma_m = 0.0;     // 0: the message's covariance (when known), else this σ per axis
  double gate_nis = 16.27;  // χ²₃(0.999)
  friend bool operator==(const GpsSpec& a, const GpsSpec& b);
};

enum class InitialAttitude { kStill, kImuOrientation, kGiven };
enum class DisturbanceMode { kOff, kDetect, kIntegrate };

struct EstimatorSpec {
  // kStill: roll, pitch and gyro bias from the mean of the still period the log starts with
  // (at least still_window_s); a log that starts moving falls back to its first sample with
  // moving_start_tilt_sigma_rad. kImuOrientation: the IMU's own roll, pitch and yaw.
  // kGiven: initial_rpy_rad.
  InitialAttitude initial_attitude = InitialAttitude::kStill;
  double still_window_s = 1.0;
  double still_gyro_radps = 0.02;
  double still_accel_mps2 = 0.2;
  double moving_start_tilt_sigma_rad = 0.175;                 // 10 deg
  Eigen::Vector3d initial_rpy_rad = Eigen::Vector3d::Zero();  // kGiven; its yaw also when no
                                                              // heading source answers at start
  // A robot file that says nothing never integrates the accelerometer into the position
  // (detect) and learns the gyro's bias at every stop; the simulated rover's file asks for the
  // push integrator of its traverses and no zero-rate updates (SimulatedRoverConfig).
  DisturbanceMode disturbance = DisturbanceMode::kDetect;
  double disturbance_sigmas = 5.0;
  double disturbance_max_fraction = 0.5;
  bool zero_rate_updates = true;
  double gravity_gate_mps2 = 0.4;
  double gravity_direction_noise_density = 0.005;
  bool fuse_gravity = true;
  bool fuse_heading = true;
  bool compensate_motion_acceleration = true;
  friend bool operator==(const EstimatorSpec& a, const EstimatorSpec& b);
};

// The roles a bag's topics can play (LogTopic::role).
inline constexpr std::string_view kTopicRoles[] = {
    "imu", "magnetometer", "gps", "wheel_odometry", "twist", "tf", "tf_static", "point_cloud"};

struct RobotConfig {
  std::string name = "sim";
  std::string base_frame = "base_link";
  // role -> topic (roles of kTopicRoles; point_cloud may list several, comma-separated).
  std::map<std::string, std::string> topics = {{"tf", "/tf"}, {"tf_static", "/tf_static"}};
  ImuSpec imu;
  WheelSpec wheels;
  HeadingSpec heading;
  GpsSpec gps;
  EstimatorSpec estimator;

  Status Validate() const;
  friend bool operator==(const RobotConfig& a, const RobotConfig& b);
};

// The simulated rover (docs/robots/sim.yaml): the defaults (the simulator's sensor presets) with
// the estimator of its traverses: disturbance integrate, no zero-rate updates.
RobotConfig SimulatedRoverConfig();

Result<RobotConfig> ParseRobotYaml(const std::string& text, const std::string& name);
Result<RobotConfig> LoadRobotFile(const std::filesystem::path& path);
// The configuration as YAML in the layout ParseRobotYaml reads, every number with 17 significant
// digits (so it reads back bit for bit).
std::string ToYaml(const RobotConfig& config);

// "role=/topic" (--topic): sets config.topics[role]; an unknown role is an error.
Status ApplyTopicOverride(const std::string& text, RobotConfig& config);

// The gravity filter's noise model for an IMU: gyro white noise = N; bias random walk =
// √(K² + 2σ_bi²/τ + σ_r² · 600 s) (instability and ramp folded in over a 10-minute horizon);
// initial bias σ = √(σ₀² + σ_bi²) plus 0.5 deg/h (docs/estimation.md §7).
QuaternionKfConfig FilterConfigFor(const ImuSpec& imu);
// Odometry3D's configuration for the robot: the filter from FilterConfigFor, the gravity and
// disturbance settings of the estimator section, the heading policy and σ, the wheel noise.
Odometry3DConfig OdometryConfigFor(const RobotConfig& robot);

std::string_view ToString(HeadingSource source);
std::string_view ToString(InitialAttitude a);
std::string_view ToString(DisturbanceMode m);
std::string_view ToString(WheelSource s);

}  // namespace terramesh::estimation
