#include "common/estimation/quaternion_kf.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "common/core/pose.hpp"

namespace terramesh::estimation {
namespace {

Status NonNegative(const char* field, double v) {
  if (!std::isfinite(v) || v < 0.0) {
    std::ostringstream s;
    s << "QuaternionKfConfig." << field << " = " << v << " must be >= 0";
    return InvalidArgument(s.str());
  }
  return Status::Ok();
}

Status Positive(const char* field, double v) {
  if (!std::isfinite(v) || v <= 0.0) {
    std::ostringstream s;
    s << "QuaternionKfConfig." << field << " = " << v << " must be > 0";
    return InvalidArgument(s.str());
  }
  return Status::Ok();
}

}  // namespace

Status QuaternionKfConfig::Validate() const {
  TM_RETURN_IF_ERROR(Positive("gyro_noise_density", gyro_noise_density));
  TM_RETURN_IF_ERROR(NonNegative("gyro_bias_random_walk", gyro_bias_random_walk));
  TM_RETURN_IF_ERROR(Positive("gravity_direction_noise_density", gravity_direction_noise_density));
  TM_RETURN_IF_ERROR(Positive("gravity_mps2", gravity_mps2));
  TM_RETURN_IF_ERROR(Positive("gravity_gate_mps2", gravity_gate_mps2));
  TM_RETURN_IF_ERROR(NonNegative("vibration_accel_sigma_mps2", vibration_accel_sigma_mps2));
  TM_RETURN_IF_ERROR(NonNegative("gravity_innovation_gate", gravity_innovation_gate));
  TM_RETURN_IF_ERROR(NonNegative("distance_noise_m2_per_m", distance_noise_m2_per_m));
  TM_RETURN_IF_ERROR(NonNegative("lateral_noise_m2_per_m", lateral_noise_m2_per_m));
  TM_RETURN_IF_ERROR(NonNegative("initial_position_sigma_m", initial_position_sigma_m));
  TM_RETURN_IF_ERROR(NonNegative("initial_tilt_sigma_rad", initial_tilt_sigma_rad));
  TM_RETURN_IF_ERROR(NonNegative("initial_yaw_sigma_rad", initial_yaw_sigma_rad));
  TM_RETURN_IF_ERROR(NonNegative("initial_bias_sigma_radps", initial_bias_sigma_radps));
  return Status::Ok();
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::RowVector3d YawJacobian(const Eigen::Matrix3d& R) {
  const double r00 = R(0, 0), r10 = R(1, 0), r20 = R(2, 0);
  const double d = std::max(r00 * r00 + r10 * r10, 1e-12);
  const Eigen::RowVector3d h_map(-r00 * r20 / d, -r10 * r20 / d, 1.0);
  return h_map * R;  // φ = R δθ
}

QuaternionKalmanFilter::QuaternionKalmanFilter(const QuaternionKfConfig& config) : config_(config) {
  const Status s = config_.Validate();
  TM_CHECK(s.ok()) << s.error().ToString();
  Reset(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
}

void QuaternionKalmanFilter::Reset(const Eigen::Quaterniond& q_map_body,
                                   const Eigen::Vector3d& p_map,
                                   const Eigen::Vector3d& gyro_bias_radps,
                                   const Matrix9d& covariance) {
  q_ = q_map_body.normalized();
  p_ = p_map;
  b_ = gyro_bias_radps;
  P_ = 0.5 * (covariance + covariance.transpose());
}

void QuaternionKalmanFilter::Reset(const Eigen::Quaterniond& q_map_body,
                                   const Eigen::Vector3d& p_map) {
  const Eigen::Matrix3d R = q_map_body.normalized().toRotationMatrix();
  // Tilt and yaw sigmas are about map axes; the error state is in the body frame.
  const Eigen::Vector3d s_map(config_.initial_tilt_sigma_rad, config_.initial_tilt_sigma_rad,
                              config_.initial_yaw_sigma_rad);
  const Eigen::Matrix3d P_map = s_map.cwiseAbs2().asDiagonal();
  Matrix9d P = Matrix9d::Zero();
  P.block<3, 3>(kPositionIndex, kPositionIndex) =
      std::pow(config_.initial_position_sigma_m, 2) * Eigen::Matrix3d::Identity();
  P.block<3, 3>(kAttitudeIndex, kAttitudeIndex) = R.transpose() * P_map * R;
  P.block<3, 3>(kBiasIndex, kBiasIndex) =
      std::pow(config_.initial_bias_sigma_radps, 2) * Eigen::Matrix3d::Identity();
  Reset(q_map_body, p_map, Eigen::Vector3d::Zero(), P);
}

Eigen::Quaterniond QuaternionKalmanFilter::AttitudeFromGravity(
    const Eigen::Vector3d& specific_force_body, double yaw_rad) {
  const Eigen::Vector3d u = specific_force_body.normalized();
  const double roll = std::atan2(u.y(), u.z());
  const double pitch = std::atan2(-u.x(), std::sqrt(u.y() * u.y() + u.z() * u.z()));
  return Eigen::Quaterniond(RotationFromRollPitchYaw(roll, pitch, yaw_rad));
}

void QuaternionKalmanFilter::Predict(const Eigen::Vector3d& gyro_radps, double v_mps, double dt_s) {
  TM_CHECK(dt_s > 0.0) << "dt_s=" << dt_s;
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  const Eigen::Vector3d w = gyro_radps - b_;
  const Eigen::Quaterniond dq = QuaternionExp(w * dt_s);
  const Eigen::Matrix3d dR = dq.toRotationMatrix();
  const Eigen::Vector3d step_body(v_mps * dt_s, 0.0, 0.0);

  p_ += R * step_body;
  q_ = (q_ * dq).normalized();

  Matrix9d F = Matrix9d::Identity();
  F.block<3, 3>(kPositionIndex, kAttitudeIndex) = -R * Skew(step_body);
  F.block<3, 3>(kAttitudeIndex, kAttitudeIndex) = dR.transpose();
  F.block<3, 3>(kAttitudeIndex, kBiasIndex) = -dt_s * Eigen::Matrix3d::Identity();

  Matrix9d Q = Matrix9d::Zero();
  const double dist = std::abs(v_mps) * dt_s;
  const Eigen::Vector3d q_p(config_.distance_noise_m2_per_m * dist,
                            config_.lateral_noise_m2_per_m * dist,
                            config_.lateral_noise_m2_per_m * dist);
  Q.block<3, 3>(kPositionIndex, kPositionIndex) = R * q_p.asDiagonal() * R.transpose();
  Q.block<3, 3>(kAttitudeIndex, kAttitudeIndex) =
      std::pow(config_.gyro_noise_density, 2) * dt_s * Eigen::Matrix3d::Identity();
  Q.block<3, 3>(kBiasIndex, kBiasIndex) =
      std::pow(config_.gyro_bias_random_walk, 2) * dt_s * Eigen::Matrix3d::Identity();

  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
}

void QuaternionKalmanFilter::Inject(const Vector9d& dx) {
  p_ += dx.segment<3>(kPositionIndex);
  const Eigen::Vector3d dtheta = dx.segment<3>(kAttitudeIndex);
  q_ = (q_ * QuaternionExp(dtheta)).normalized();
  b_ += dx.segment<3>(kBiasIndex);
  // Reset Jacobian of the attitude error: G = I − ½[δθ]×.
  Matrix9d G = Matrix9d::Identity();
  G.block<3, 3>(kAttitudeIndex, kAttitudeIndex) -= 0.5 * Skew(dtheta);
  P_ = G * P_ * G.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
}

GravityUpdate QuaternionKalmanFilter::UpdateGravity(const Eigen::Vector3d& f_body, double dt_s) {
  TM_CHECK(dt_s > 0.0) << "dt_s=" << dt_s;
  GravityUpdate out;
  const double norm = f_body.norm();
  out.norm_error_mps2 = norm - config_.gravity_mps2;
  const double vib = config_.vibration_accel_sigma_mps2;
  if (!(std::abs(out.norm_error_mps2) <= std::max(config_.gravity_gate_mps2, 3.0 * vib))) {
    out.outcome = GravityUpdate::Outcome::kGatedNorm;
    return out;
  }
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  const Eigen::Vector3d h = R.transpose().col(2);  // body "up"
  const Eigen::Vector3d r = f_body / norm - h;
  Eigen::Matrix<double, 3, 9> H = Eigen::Matrix<double, 3, 9>::Zero();
  H.block<3, 3>(0, kAttitudeIndex) = Skew(h);
  const double sigma2 = std::pow(config_.gravity_direction_noise_density, 2) / dt_s +
                        std::pow(vib / config_.gravity_mps2, 2);
  const Eigen::Matrix3d Rn = sigma2 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d S = H * P_ * H.transpose() + Rn;
  const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
  out.nis = r.dot(S_ldlt.solve(r));
  if (config_.gravity_innovation_gate > 0.0 && out.nis > config_.gravity_innovation_gate) {
    out.outcome = GravityUpdate::Outcome::kGatedInnovation;
    return out;
  }
  const Eigen::Matrix<double, 9, 3> K = S_ldlt.solve(H * P_).transpose();
  const Vector9d dx = K * r;
  const Matrix9d IKH = Matrix9d::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * Rn * K.transpose();
  out.correction_rad = dx.segment<3>(kAttitudeIndex);
  Inject(dx);
  return out;
}

YawUpdate QuaternionKalmanFilter::UpdateYaw(double heading_rad, double sigma_rad) {
  TM_CHECK(sigma_rad > 0.0) << "sigma_rad=" << sigma_rad;
  YawUpdate out;
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  const double yaw_before = yaw_rad();
  out.innovation_rad = WrapAngle(heading_rad - yaw_before);
  Eigen::Matrix<double, 1, 9> H = Eigen::Matrix<double, 1, 9>::Zero();
  H.block<1, 3>(0, kAttitudeIndex) = YawJacobian(R);
  const double S = (H * P_ * H.transpose())(0, 0) + sigma_rad * sigma_rad;
  out.nis = out.innovation_rad * out.innovation_rad / S;
  const Vector9d K = P_ * H.transpose() / S;
  const Vector9d dx = K * out.innovation_rad;
  const Matrix9d IKH = Matrix9d::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + sigma_rad * sigma_rad * K * K.transpose();
  Inject(dx);
  out.correction_rad = WrapAngle(yaw_rad() - yaw_before);
  return out;
}

double QuaternionKalmanFilter::UpdateZeroRate(const Eigen::Vector3d& gyro_radps,
                                              double sigma_radps) {
  TM_CHECK(sigma_radps > 0.0) << "sigma_radps=" << sigma_radps;
  const Eigen::Vector3d r = gyro_radps - b_;
  const Eigen::Matrix3d Rn = sigma_radps * sigma_radps * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d S = P_.block<3, 3>(kBiasIndex, kBiasIndex) + Rn;
  const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
  Eigen::Matrix<double, 3, 9> H = Eigen::Matrix<double, 3, 9>::Zero();
  H.block<3, 3>(0, kBiasIndex).setIdentity();
  const Eigen::Matrix<double, 9, 3> K = S_ldlt.solve(H * P_).transpose();
  const Matrix9d IKH = Matrix9d::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * Rn * K.transpose();
  Inject(K * r);
  return r.dot(S_ldlt.solve(r));
}

PositionUpdate QuaternionKalmanFilter::UpdatePosition(const Eigen::Vector3d& z_map,
                                                      const Eigen::Vector3d& lever_body_m,
                                                      const Eigen::Matrix3d& covariance_map,
                                                      double gate_nis) {
  PositionUpdate out;
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  out.innovation_m = z_map - (p_ + R * lever_body_m);
  Eigen::Matrix<double, 3, 9> H = Eigen::Matrix<double, 3, 9>::Zero();
  H.block<3, 3>(0, kPositionIndex).setIdentity();
  H.block<3, 3>(0, kAttitudeIndex) = -R * Skew(lever_body_m);
  const Eigen::Matrix3d Rn = 0.5 * (covariance_map + covariance_map.transpose());
  const Eigen::Matrix3d S = H * P_ * H.transpose() + Rn;
  const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
  out.nis = out.innovation_m.dot(S_ldlt.solve(out.innovation_m));
  if (gate_nis > 0.0 && !(out.nis <= gate_nis)) return out;
  const Eigen::Matrix<double, 9, 3> K = S_ldlt.solve(H * P_).transpose();
  const Matrix9d IKH = Matrix9d::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * Rn * K.transpose();
  Inject(K * out.innovation_m);
  out.applied = true;
  return out;
}

void QuaternionKalmanFilter::ShiftPosition(const Eigen::Vector3d& dp_map,
                                           const Eigen::Matrix3d& covariance_map) {
  TM_CHECK(dp_map.allFinite()) << "dp_map=" << dp_map.transpose();
  p_ += dp_map;
  P_.block<3, 3>(kPositionIndex, kPositionIndex) +=
      0.5 * (covariance_map + covariance_map.transpose());
}

double QuaternionKalmanFilter::yaw_rad() const {
  const Eigen::Matrix3d R = q_.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

double QuaternionKalmanFilter::YawVariance() const {
  const Eigen::RowVector3d J = YawJacobian(q_.toRotationMatrix());
  return (J * P_.block<3, 3>(kAttitudeIndex, kAttitudeIndex) * J.transpose())(0, 0);
}

}  // namespace terramesh::estimation
