#include "common/estimation/odometry3d.hpp"

#include <cmath>
#include <sstream>
#include <string>

namespace terramesh::estimation {
namespace {

Status Check(const char* field, double v, bool positive) {
  if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0)) {
    std::ostringstream s;
    s << "Odometry3DConfig." << field << " = " << v
      << (positive ? " must be > 0" : " must be >= 0");
    return InvalidArgument(s.str());
  }
  return Status::Ok();
}

}  // namespace

Result<CompassPolicy> ParseCompassPolicy(std::string_view name) {
  if (name == "stopped") return CompassPolicy::kStopped;
  if (name == "always") return CompassPolicy::kAlways;
  if (name == "never") return CompassPolicy::kNever;
  return InvalidArgument("unknown compass policy '" + std::string(name) +
                         "' (expected stopped, always or never)");
}

std::string_view ToString(CompassPolicy policy) {
  switch (policy) {
    case CompassPolicy::kStopped:
      return "stopped";
    case CompassPolicy::kAlways:
      return "always";
    case CompassPolicy::kNever:
      return "never";
  }
  return "?";
}

Status Odometry3DConfig::Validate() const {
  TM_RETURN_IF_ERROR(filter.Validate());
  TM_RETURN_IF_ERROR(Check("compass_sigma_rad", compass_sigma_rad, true));
  TM_RETURN_IF_ERROR(Check("stopped_speed_mps", stopped_speed_mps, false));
  TM_RETURN_IF_ERROR(Check("stopped_yaw_rate_radps", stopped_yaw_rate_radps, false));
  TM_RETURN_IF_ERROR(Check("still_gyro_radps", still_gyro_radps, false));
  TM_RETURN_IF_ERROR(Check("still_accel_mps2", still_accel_mps2, false));
  TM_RETURN_IF_ERROR(Check("stopped_settle_s", stopped_settle_s, false));
  TM_RETURN_IF_ERROR(Check("accel_window_s", accel_window_s, true));
  TM_RETURN_IF_ERROR(Check("wheel_timeout_s", wheel_timeout_s, true));
  TM_RETURN_IF_ERROR(Check("disturbance_threshold_mps2", disturbance_threshold_mps2, true));
  TM_RETURN_IF_ERROR(Check("disturbance_sigmas", disturbance_sigmas, false));
  TM_RETURN_IF_ERROR(Check("disturbance_filter_s", disturbance_filter_s, true));
  TM_RETURN_IF_ERROR(Check("disturbance_lookback_s", disturbance_lookback_s, false));
  TM_RETURN_IF_ERROR(Check("disturbance_bias_s", disturbance_bias_s, false));
  TM_RETURN_IF_ERROR(Check("disturbance_quiet_s", disturbance_quiet_s, true));
  TM_RETURN_IF_ERROR(Check("disturbance_max_s", disturbance_max_s, true));
  TM_RETURN_IF_ERROR(
      Check("disturbance_accel_noise_density", disturbance_accel_noise_density, false));
  TM_RETURN_IF_ERROR(Check("disturbance_accel_bias_mps2", disturbance_accel_bias_mps2, false));
  TM_RETURN_IF_ERROR(Check("vibration_accel_sigma_mps2", vibration_accel_sigma_mps2, false));
  TM_RETURN_IF_ERROR(Check("wheel_speed_sigma_mps", wheel_speed_sigma_mps, false));
  TM_RETURN_IF_ERROR(Check("wheel_slip_sigma", wheel_slip_sigma, false));
  TM_RETURN_IF_ERROR(Check("disturbance_max_fraction", disturbance_max_fraction, true));
  TM_RETURN_IF_ERROR(Check("disturbance_budget_min_s", disturbance_budget_min_s, false));
  return Status::Ok();
}

Odometry3D::Odometry3D(const Odometry3DConfig& config) : config_(config), filter_(config.filter) {
  const Status s = config_.Validate();
  TM_CHECK(s.ok()) << s.error().ToString();
}

void Odometry3D::Initialize(double t_s, const Eigen::Vector3d& p_map,
                            const Eigen::Vector3d& specific_force, double yaw_rad) {
  filter_.Reset(QuaternionKalmanFilter::AttitudeFromGravity(specific_force, yaw_rad), p_map);
  t_s_ = t_s;
  still_since_s_ = t_s;
  initialized_ = true;
}

void Odometry3D::Initialize(double t_s, const Eigen::Quaterniond& q_map_body,
                            const Eigen::Vector3d& p_map, const Eigen::Vector3d& gyro_bias_radps,
                            const Matrix9d& covariance) {
  filter_.Reset(q_map_body, p_map, gyro_bias_radps, covariance);
  t_s_ = t_s;
  still_since_s_ = t_s;
  initialized_ = true;
}

void Odometry3D::AddWheels(const WheelReading& wheels) {
  ++stats_.wheel_samples;
  any_wheels_ = true;
  last_wheels_ = wheels;
  wheel_window_.push_back(wheels);
  while (!wheel_window_.empty() &&
         wheel_window_.front().t_s < wheels.t_s - config_.accel_window_s) {
    wheel_window_.pop_front();
  }
  const bool wheels_still = std::abs(wheels.v_mps) <= config_.stopped_speed_mps &&
                            std::abs(wheels.omega_radps) <= config_.stopped_yaw_rate_radps;
  if (!wheels_still) {
    still_ = false;
  } else if (!still_) {
    still_ = true;
    still_since_s_ = wheels.t_s;
  }
}

double Odometry3D::HeldSpeed(double t_s) const {
  if (!last_wheels_ || t_s - last_wheels_->t_s > config_.wheel_timeout_s) return 0.0;
  return last_wheels_->v_mps;
}

double Odometry3D::SpeedSlope() const {
  const size_t n = wheel_window_.size();
  if (n < 3) return 0.0;
  double mt = 0.0, mv = 0.0;
  for (const WheelReading& w : wheel_window_) {
    mt += w.t_s;
    mv += w.v_mps;
  }
  mt /= static_cast<double>(n);
  mv /= static_cast<double>(n);
  double stt = 0.0, stv = 0.0;
  for (const WheelReading& w : wheel_window_) {
    stt += (w.t_s - mt) * (w.t_s - mt);
    stv += (w.t_s - mt) * (w.v_mps - mv);
  }
  return stt > 0.0 ? stv / stt : 0.0;
}

std::optional<GravityUpdate> Odometry3D::AddImu(const ImuReading& reading) {
  TM_CHECK(initialized_) << "Odometry3D::AddImu before Initialize";
  const double dt = reading.t_s - t_s_;
  if (!(dt > 0.0)) return std::nullopt;
  if (stats_.imu_samples == 0) stats_.first_t_s = t_s_;
  ++stats_.imu_samples;
  const double v = HeldSpeed(reading.t_s);
  last_rate_ = reading.gyro_radps - filter_.gyro_bias();
  filter_.Predict(reading.gyro_radps, v, dt);
  stats_.distance_m += std::abs(v) * dt;
  t_s_ = reading.t_s;
  stats_.last_t_s = t_s_;

  if (!any_wheels_) {
    const bool still =
        (reading.gyro_radps - filter_.gyro_bias()).norm() <= config_.still_gyro_radps &&
        std::abs(reading.accel_mps2.norm() - config_.filter.gravity_mps2) <=
            config_.still_accel_mps2;
    if (!still) {
      still_ = false;
    } else if (!still_) {
      still_ = true;
      still_since_s_ = reading.t_s;
    }
  }
  if (stopped()) {
    stats_.stopped_s += dt;
    if (config_.zero_rate_updates) {
      filter_.UpdateZeroRate(reading.gyro_radps, config_.filter.gyro_noise_density / std::sqrt(dt));
      ++stats_.zero_rate_applied;
    }
  }

  Eigen::Vector3d f = reading.accel_mps2;
  if (any_wheels_) {
    const Eigen::Vector3d w = reading.gyro_radps - filter_.gyro_bias();
    const Eigen::Vector3d f_compensated = f - Eigen::Vector3d(SpeedSlope(), v * w.z(), -v * w.y());
    if (config_.compensate_motion_acceleration) f = f_compensated;
    if ((config_.integrate_disturbances || config_.detect_disturbances) &&
        config_.compensate_motion_acceleration &&
        TrackDisturbance(reading.t_s, dt, f_compensated, v, w.z())) {
      ++stats_.gravity_suspended;
      GravityUpdate suspended;
      suspended.outcome = GravityUpdate::Outcome::kSuspended;
      suspended.norm_error_mps2 = f.norm() - config_.filter.gravity_mps2;
      return suspended;
    }
  }
  if (!config_.gravity_updates) return std::nullopt;
  GravityUpdate g = filter_.UpdateGravity(f, dt);
  switch (g.outcome) {
    case GravityUpdate::Outcome::kApplied:
      ++stats_.gravity_applied;
      break;
    case GravityUpdate::Outcome::kGatedNorm:
      ++stats_.gravity_gated_norm;
      break;
    case GravityUpdate::Outcome::kGatedInnovation:
      ++stats_.gravity_gated_innovation;
      break;
    case GravityUpdate::Outcome::kSuspended:
      ++stats_.gravity_suspended;
      break;
  }
  return g;
}

double Odometry3D::DisturbanceThreshold(double v_mps, double omega_z_radps, double dt_s) const {
  // What the moving mean scatters by without a disturbance: the accelerometer's white noise over
  // the filter window, g times the filter's roll uncertainty (δa_lat ≈ g δφ_x), the vibration
  // averaged over the window's samples, and the error of the removed centripetal term v ω_z.
  const double na = config_.disturbance_accel_noise_density;
  const double roll_var = filter_.covariance()(kAttitudeIndex, kAttitudeIndex);
  const double g = config_.filter.gravity_mps2;
  const double tf = config_.disturbance_filter_s;
  const double vib = config_.vibration_accel_sigma_mps2;
  const double centripetal = std::abs(omega_z_radps) * config_.wheel_speed_sigma_mps +
                             std::abs(v_mps * omega_z_radps) * config_.wheel_slip_sigma;
  const double var = na * na / tf + g * g * roll_var + vib * vib * std::min(1.0, dt_s / tf) +
                     centripetal * centripetal;
  return std::max(config_.disturbance_threshold_mps2, config_.disturbance_sigmas * std::sqrt(var));
}

bool Odometry3D::TrackDisturbance(double t_s, double dt_s, const Eigen::Vector3d& f_c, double v_mps,
                                  double omega_z_radps) {
  const Eigen::Matrix3d R = filter_.attitude().toRotationMatrix();
  Eigen::Vector3d n(-R(1, 0), R(0, 0), 0.0);          // e_z × x_body: the horizontal left
  if (n.norm() < 1e-6) return disturbed_ && acting_;  // body x vertical: no sideways direction
  n.normalize();
  LateralSample sample{t_s, dt_s, n.dot(R * f_c), n};

  lateral_filter_.push_back(sample);
  lateral_filter_sum_ += sample.a_lat_mps2;
  while (lateral_filter_.front().t_s <= t_s - config_.disturbance_filter_s) {
    lateral_filter_sum_ -= lateral_filter_.front().a_lat_mps2;
    lateral_filter_.pop_front();
  }
  const double mean = lateral_filter_sum_ / static_cast<double>(lateral_filter_.size());
  const double threshold = DisturbanceThreshold(v_mps, omega_z_radps, dt_s);

  // The budget: a detector that holds most of a drive is reading the robot's own motion.
  if (!stats_.disturbance_saturated && first_window_s_ >= 0.0 &&
      t_s - first_window_s_ >= config_.disturbance_budget_min_s) {
    const double held = stats_.disturbance_s + (disturbed_ ? t_s - disturbance_start_s_ : 0.0);
    if (held > config_.disturbance_max_fraction * (t_s - first_window_s_)) {
      stats_.disturbance_saturated = true;
      stats_.disturbance_saturated_at_s = t_s;
      if (disturbed_) CloseDisturbance();
    }
  }

  if (!disturbed_) {
    lateral_recent_.push_back(sample);
    const double keep_s = config_.disturbance_lookback_s + config_.disturbance_bias_s;
    while (lateral_recent_.front().t_s <= t_s - keep_s) lateral_recent_.pop_front();
    const double covered_s =
        lateral_filter_.back().t_s - lateral_filter_.front().t_s + lateral_filter_.front().dt_s;
    if (covered_s < config_.disturbance_filter_s - 1e-9 || std::abs(mean) <= threshold) {
      return false;
    }
    // Opened. The bias: the mean before the lookback; then integrate from the lookback on (the
    // motion started before the mean crossed the threshold).
    disturbed_ = true;
    acting_ = config_.integrate_disturbances && !stats_.disturbance_saturated;
    if (first_window_s_ < 0.0) first_window_s_ = t_s;
    if (acting_) {
      ++stats_.disturbances;
    } else {
      ++stats_.disturbances_detected_only;
    }
    const double lookback_from_s = t_s - config_.disturbance_lookback_s;
    double bias_sum = 0.0;
    int bias_n = 0;
    for (const LateralSample& r : lateral_recent_) {
      if (r.t_s > lookback_from_s) break;
      bias_sum += r.a_lat_mps2;
      ++bias_n;
    }
    lateral_bias_mps2_ = bias_n > 0 ? bias_sum / bias_n : 0.0;
    disturbance_quiet_since_s_ = t_s;
    lateral_velocity_mps_ = 0.0;
    disturbance_dp_.setZero();
    disturbance_n_ = n;
    disturbance_start_s_ = t_s;
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    for (const LateralSample& r : lateral_recent_) {
      if (r.t_s <= lookback_from_s) continue;
      disturbance_start_s_ = std::min(disturbance_start_s_, r.t_s - r.dt_s);
      const double u0 = lateral_velocity_mps_;
      lateral_velocity_mps_ += (r.a_lat_mps2 - lateral_bias_mps2_) * r.dt_s;
      dp += 0.5 * (u0 + lateral_velocity_mps_) * r.dt_s * r.n_map;
    }
    lateral_recent_.clear();
    if (acting_) {
      filter_.ShiftPosition(dp, Eigen::Matrix3d::Zero());
      disturbance_dp_ += dp;
    }
    DisturbanceWindow w;
    w.start_s = disturbance_start_s_;
    w.detected_s = t_s;
    w.end_s = t_s;
    w.peak_mps2 = std::abs(mean);
    w.threshold_mps2 = threshold;
    w.integrated = acting_;
    windows_.push_back(w);
    return acting_;
  }
  DisturbanceWindow& w = windows_.back();
  w.peak_mps2 = std::max(w.peak_mps2, std::abs(mean));
  w.end_s = t_s;
  if (acting_) {
    const double u0 = lateral_velocity_mps_;
    lateral_velocity_mps_ += (sample.a_lat_mps2 - lateral_bias_mps2_) * dt_s;
    const Eigen::Vector3d dp = 0.5 * (u0 + lateral_velocity_mps_) * dt_s * n;
    filter_.ShiftPosition(dp, Eigen::Matrix3d::Zero());
    disturbance_dp_ += dp;
  }
  if (std::abs(mean) > 0.5 * threshold) disturbance_quiet_since_s_ = t_s;
  const bool acting = acting_;
  if (t_s - disturbance_quiet_since_s_ >= config_.disturbance_quiet_s ||
      t_s - disturbance_start_s_ >= config_.disturbance_max_s) {
    CloseDisturbance();
  }
  return acting;
}

void Odometry3D::CloseDisturbance() {
  const double T = t_s_ - disturbance_start_s_;
  if (acting_) {
    // The window's sideways uncertainty: white noise and a residual bias integrated twice.
    const double na = config_.disturbance_accel_noise_density;
    const double ba = config_.disturbance_accel_bias_mps2;
    const double var = na * na * T * T * T / 3.0 + ba * ba * T * T * T * T / 4.0;
    filter_.ShiftPosition(Eigen::Vector3d::Zero(),
                          var * disturbance_n_ * disturbance_n_.transpose());
    stats_.disturbance_displacement_m += disturbance_dp_.norm();
  }
  if (!windows_.empty()) {
    windows_.back().end_s = t_s_;
    windows_.back().displacement_m = acting_ ? disturbance_dp_.norm() : 0.0;
  }
  stats_.disturbance_s += T;
  disturbed_ = false;
  acting_ = false;
  lateral_velocity_mps_ = 0.0;  // the wheels hold the rover again: no sideways velocity
  lateral_recent_.clear();
}

bool Odometry3D::stopped() const {
  return still_ && t_s_ - still_since_s_ >= config_.stopped_settle_s;
}

std::optional<YawUpdate> Odometry3D::AddCompass(const CompassReading& reading) {
  return AddHeading(reading, config_.compass_sigma_rad);
}

PositionUpdate Odometry3D::AddPosition(const Eigen::Vector3d& z_map,
                                       const Eigen::Vector3d& lever_body_m,
                                       const Eigen::Matrix3d& covariance_map, double gate_nis) {
  TM_CHECK(initialized_) << "Odometry3D::AddPosition before Initialize";
  PositionUpdate u = filter_.UpdatePosition(z_map, lever_body_m, covariance_map, gate_nis);
  if (u.applied) {
    ++stats_.position_applied;
  } else {
    ++stats_.position_gated;
  }
  return u;
}

std::optional<YawUpdate> Odometry3D::AddHeading(const CompassReading& reading, double sigma_rad) {
  TM_CHECK(initialized_) << "Odometry3D::AddHeading before Initialize";
  switch (config_.compass_policy) {
    case CompassPolicy::kNever:
      ++stats_.compass_ignored_policy;
      return std::nullopt;
    case CompassPolicy::kStopped:
      if (!stopped()) {
        ++stats_.compass_ignored_moving;
        return std::nullopt;
      }
      break;
    case CompassPolicy::kAlways:
      break;
  }
  ++stats_.compass_applied;
  return filter_.UpdateYaw(reading.heading_rad, sigma_rad);
}

EstimatedPose Odometry3D::Estimate() const {
  EstimatedPose e;
  e.t_s = t_s_;
  e.T_map_base = MakePose(filter_.position(), filter_.attitude().toRotationMatrix());
  e.covariance = filter_.covariance().block<6, 6>(kPositionIndex, kPositionIndex);
  e.yaw_sigma_rad = std::sqrt(std::max(filter_.YawVariance(), 0.0));
  e.gyro_bias_radps = filter_.gyro_bias();
  e.gyro_bias_covariance = filter_.covariance().block<3, 3>(kBiasIndex, kBiasIndex);
  return e;
}

WheelOnlyOdometry::WheelOnlyOdometry(double t_s, double x_m, double y_m, double z_m, double yaw_rad)
    : t_s_(t_s), x_(x_m), y_(y_m), z_(z_m), yaw_(yaw_rad) {}

void WheelOnlyOdometry::AddWheels(const WheelReading& wheels) {
  const double dt = wheels.t_s - t_s_;
  if (dt > 0.0) {
    const double yaw_mid = yaw_ + 0.5 * w_ * dt;
    x_ += v_ * std::cos(yaw_mid) * dt;
    y_ += v_ * std::sin(yaw_mid) * dt;
    yaw_ = WrapAngle(yaw_ + w_ * dt);
    t_s_ = wheels.t_s;
  }
  v_ = wheels.v_mps;
  w_ = wheels.omega_radps;
}

Pose3 WheelOnlyOdometry::pose() const { return MakePose2D(x_, y_, yaw_, z_); }

}  // namespace terramesh::estimation
