// 3D odometry (docs/estimation.md §4, seed §5.1): gyro rates integrated on SO(3), wheel speed
// along the estimated 3-D attitude, pitch and roll corrected from gravity by the quaternion Kalman
// filter (quaternion_kf.hpp), yaw from the compass only while the rover stands still (its motors
// corrupt the compass). Covariances are reported with the pose. Also the 2-D wheel-only odometry
// the paper compares against.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/estimation/quaternion_kf.hpp"
#include "common/estimation/sensor_readings.hpp"

namespace terramesh::estimation {

enum class CompassPolicy { kStopped, kAlways, kNever };
// "stopped", "always", "never".
Result<CompassPolicy> ParseCompassPolicy(std::string_view name);
std::string_view ToString(CompassPolicy policy);

struct Odometry3DConfig {
  QuaternionKfConfig filter;
  CompassPolicy compass_policy = CompassPolicy::kStopped;
  double compass_sigma_rad = 0.0175;  // 1 deg
  // Stopped: wheels (when any were read) below these for stopped_settle_s; with no wheels, the
  // gyro norm below still_gyro_radps and | |f| − g | below still_accel_mps2 instead.
  double stopped_speed_mps = 1.0e-3;
  double stopped_yaw_rate_radps = 1.0e-3;
  double still_gyro_radps = 0.02;
  double still_accel_mps2 = 0.2;
  double stopped_settle_s = 0.5;
  // Remove the motion acceleration a = (dv/dt, v ω_z, −v ω_y) (body) from f before the gravity
  // update, with v from the wheels and dv/dt their least-squares slope over the window.
  bool compensate_motion_acceleration = true;
  double accel_window_s = 0.2;
  // A wheel reading older than this is treated as v = 0 (the wheels stopped reporting).
  double wheel_timeout_s = 0.5;
  // Disturbances (a push, a slide: docs/estimation.md §4). With wheels, the horizontal sideways
  // residual a_lat = n · (R̂ f_c) of the motion-compensated specific force f_c (n: the horizontal
  // left of the body, n ⊥ e_z so gravity drops out) is zero while the wheels explain the motion.
  // When its mean over disturbance_filter_s exceeds the threshold — disturbance_threshold_mps2,
  // or disturbance_sigmas times the mean's spread without a disturbance,
  // √(N_a²/disturbance_filter_s + g² σ²_roll), if larger — the rover is being moved sideways: the
  // gravity update is suspended (the push would tilt it) and a_lat is integrated twice into the
  // position, from disturbance_lookback_s before the detection until it has stayed below half the
  // threshold for disturbance_quiet_s (at most disturbance_max_s), less its mean over the
  // disturbance_bias_s before the lookback (the residual tilt error × g and accelerometer bias,
  // which the gravity filter leaves). Outside such a window the sideways velocity is zero (the
  // non-holonomic constraint). Needs compensate_motion_acceleration (without it the gravity
  // filter's tilt carries the centripetal acceleration and a_lat is not zero).
  bool integrate_disturbances = true;
  // Without integrate_disturbances: still detect and report the windows (stats, windows()), but
  // neither suspend the gravity update nor move the position.
  bool detect_disturbances = false;
  double disturbance_threshold_mps2 = 0.1;
  double disturbance_sigmas = 5.0;
  double disturbance_filter_s = 0.1;
  double disturbance_lookback_s = 0.5;
  double disturbance_bias_s = 2.0;
  double disturbance_quiet_s = 0.5;
  double disturbance_max_s = 5.0;
  // The position covariance a window adds, sideways: N_a² T³/3 + b_a² T⁴/4 (white noise and a
  // residual bias integrated twice over the window's T).
  double disturbance_accel_noise_density = 3.0e-3;  // N_a, m/s²/√Hz (IMU300 class)
  double disturbance_accel_bias_mps2 = 0.01;        // b_a: 1 mg
  // What else scatters a_lat on a real drive, added in quadrature to the threshold's σ: the
  // accelerometer's vibration (σ per sample, averaged over the filter window like white noise),
  // and the error of the removed centripetal term v ω_z: |ω_z| σ_v + |v ω_z| σ_slip.
  double vibration_accel_sigma_mps2 = 0.0;
  double wheel_speed_sigma_mps = 0.0;
  double wheel_slip_sigma = 0.0;
  // The detector may hold at most this fraction of the time since the first window opened
  // (counted once disturbance_budget_min_s have passed); beyond it the detector is declared
  // saturated (stats.disturbance_saturated, with the time): it stops suspending gravity and
  // integrating, and only counts. 1: no limit.
  double disturbance_max_fraction = 0.5;
  double disturbance_budget_min_s = 30.0;
  // Zero-rate updates: while stopped (wheels still for stopped_settle_s), the gyro reads its own
  // bias, ω_m = b + n, an update of the bias block with σ² = N_g²/dt (docs/estimation.md §7).
  bool zero_rate_updates = false;
  // Gravity updates at all (off: gyro and wheels only, for comparisons).
  bool gravity_updates = true;

  Status Validate() const;
};

struct EstimatedPose {
  double t_s = 0.0;
  Pose3 T_map_base = Pose3::Identity();
  // Covariance of (δp [m], δθ [rad]): δp in the map, δθ the body-frame rotation error.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double yaw_sigma_rad = 0.0;
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d gyro_bias_covariance = Eigen::Matrix3d::Zero();
};

// One opened disturbance window.
struct DisturbanceWindow {
  double start_s = 0.0;  // the lookback's start
  double detected_s = 0.0;
  double end_s = 0.0;           // == detected_s while open
  double peak_mps2 = 0.0;       // largest |mean a_lat| in the window
  double threshold_mps2 = 0.0;  // at the detection
  double displacement_m = 0.0;  // integrated (0 when only detected)
  bool integrated = false;
};

struct Odometry3DStats {
  int64_t imu_samples = 0;
  int64_t wheel_samples = 0;
  int64_t gravity_applied = 0;
  int64_t gravity_gated_norm = 0;
  int64_t gravity_gated_innovation = 0;
  int64_t compass_applied = 0;
  int64_t compass_ignored_moving = 0;       // policy kStopped while the rover moved
  int64_t compass_ignored_policy = 0;       // policy kNever
  int64_t disturbances = 0;                 // windows of integrated sideways motion
  int64_t gravity_suspended = 0;            // gravity samples skipped inside those windows
  double disturbance_s = 0.0;               // total window time
  double disturbance_displacement_m = 0.0;  // Σ |displacement| of the windows
  double distance_m = 0.0;                  // |v| dt summed
  int64_t disturbances_detected_only = 0;   // windows seen but not acted on (detect mode,
                                            // or after saturation)
  bool disturbance_saturated = false;
  double disturbance_saturated_at_s = 0.0;
  int64_t zero_rate_applied = 0;
  int64_t position_applied = 0;
  int64_t position_gated = 0;
  double stopped_s = 0.0;  // time spent stopped (IMU-sample weighted)
  double first_t_s = 0.0;
  double last_t_s = 0.0;
};

class Odometry3D {
 public:
  // TM_CHECKs config.Validate().
  explicit Odometry3D(const Odometry3DConfig& config = {});

  // Roll and pitch from the specific force (mean of a still period), yaw given (e.g. the
  // compass), with the configured initial sigmas.
  void Initialize(double t_s, const Eigen::Vector3d& p_map, const Eigen::Vector3d& specific_force,
                  double yaw_rad);
  // An exact start (state and covariance).
  void Initialize(double t_s, const Eigen::Quaterniond& q_map_body, const Eigen::Vector3d& p_map,
                  const Eigen::Vector3d& gyro_bias_radps, const Matrix9d& covariance);
  bool initialized() const { return initialized_; }

  void AddWheels(const WheelReading& wheels);
  // Propagates to reading.t_s with the held wheel speed, then corrects from gravity.
  // A reading not after the previous one is ignored (returns std::nullopt).
  std::optional<GravityUpdate> AddImu(const ImuReading& reading);
  // Applies the reading if the policy allows it now; returns the update when applied.
  std::optional<YawUpdate> AddCompass(const CompassReading& reading);
  // The same with its own σ (e.g. the yaw of an IMU's orientation output).
  std::optional<YawUpdate> AddHeading(const CompassReading& reading, double sigma_rad);
  // A position fix (GPS antenna at lever_body_m), gated at gate_nis (0: never).
  PositionUpdate AddPosition(const Eigen::Vector3d& z_map, const Eigen::Vector3d& lever_body_m,
                             const Eigen::Matrix3d& covariance_map, double gate_nis);

  bool stopped() const;
  bool disturbed() const { return disturbed_; }
  const std::vector<DisturbanceWindow>& windows() const { return windows_; }
  // The rate the last IMU sample applied to the filter (bias-corrected, body frame).
  const Eigen::Vector3d& last_rate_radps() const { return last_rate_; }
  EstimatedPose Estimate() const;
  const Odometry3DStats& stats() const { return stats_; }
  const QuaternionKalmanFilter& filter() const { return filter_; }
  const Odometry3DConfig& config() const { return config_; }

 private:
  double HeldSpeed(double t_s) const;
  double SpeedSlope() const;
  // One IMU sample of the disturbance detector / integrator; returns whether a window is open.
  bool TrackDisturbance(double t_s, double dt_s, const Eigen::Vector3d& f_compensated_body,
                        double v_mps, double omega_z_radps);
  void CloseDisturbance();
  double DisturbanceThreshold(double v_mps, double omega_z_radps, double dt_s) const;

  struct LateralSample {
    double t_s = 0.0;
    double dt_s = 0.0;
    double a_lat_mps2 = 0.0;
    Eigen::Vector3d n_map = Eigen::Vector3d::Zero();
  };

  Odometry3DConfig config_;
  QuaternionKalmanFilter filter_;
  bool initialized_ = false;
  double t_s_ = 0.0;
  std::optional<WheelReading> last_wheels_;
  std::deque<WheelReading> wheel_window_;
  bool any_wheels_ = false;
  double still_since_s_ = 0.0;
  bool still_ = false;
  std::deque<LateralSample> lateral_recent_;  // bias window + lookback while no window is open
  std::deque<LateralSample> lateral_filter_;  // the moving mean's window
  double lateral_filter_sum_ = 0.0;
  bool disturbed_ = false;
  double disturbance_start_s_ = 0.0;
  double disturbance_quiet_since_s_ = 0.0;
  double lateral_velocity_mps_ = 0.0;
  double lateral_bias_mps2_ = 0.0;
  Eigen::Vector3d disturbance_dp_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_n_ = Eigen::Vector3d::Zero();
  bool acting_ = false;  // the open window suspends gravity and integrates
  double first_window_s_ = -1.0;
  std::vector<DisturbanceWindow> windows_;
  Eigen::Vector3d last_rate_ = Eigen::Vector3d::Zero();
  Odometry3DStats stats_;
};

// 2-D dead reckoning from the wheels alone (the paper's comparison): yaw from (v_R − v_L)/B,
// position in the plane z = z0.
class WheelOnlyOdometry {
 public:
  WheelOnlyOdometry(double t_s, double x_m, double y_m, double z_m, double yaw_rad);
  void AddWheels(const WheelReading& wheels);  // integrates the previous reading up to this one
  Pose3 pose() const;
  double yaw_rad() const { return yaw_; }

 private:
  double t_s_;
  double x_, y_, z_, yaw_;
  double v_ = 0.0;
  double w_ = 0.0;
};

}  // namespace terramesh::estimation
