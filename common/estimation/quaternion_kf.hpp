// The multiplicative quaternion Kalman filter of 3D odometry (docs/estimation.md §3, seed §5.1).
//
// Nominal state: position p (map), attitude q = q_map_body, gyro bias b. Error state (9):
//   δx = (δp, δθ, δb),  p = p̂ + δp,  q = q̂ ⊗ Exp(δθ)  (δθ in the body frame),  b = b̂ + δb.
// Propagation with ω̂ = ω_m − b̂ over dt (ΔR = Exp(ω̂ dt)):
//   q̂ ← q̂ ⊗ Exp(ω̂ dt),  p̂ ← p̂ + R̂ e_x v dt
//   δp ← δp − R̂ [e_x v dt]× δθ,   δθ ← ΔRᵀ δθ − dt δb + n_θ,   δb ← δb + n_b
//   Q: n_θ ~ N(0, N_g² dt I), n_b ~ N(0, K_b² dt I), n_p ~ R̂ diag(q_long, q_lat, q_lat) R̂ᵀ |v dt|.
// Gravity: y = f/|f| ≈ R̂ᵀ e_z + [R̂ᵀ e_z]× δθ + n, n ~ N(0, σ² I), σ = d / √dt; rejected when
// | |f| − g | exceeds the gate (rocks, bumps) or, optionally, when the innovation's Mahalanobis
// distance does. Gravity carries no yaw: [h]× h = 0.
// Yaw: ψ = atan2(R10, R00) with ∂ψ/∂φ = (−r00 r20, −r10 r20, r00² + r10²)/(r00² + r10²) for a map
// rotation φ = R̂ δθ.
// Updates use the Joseph form; the error is folded into the nominal state and reset to zero.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/core/error.hpp"

namespace terramesh::estimation {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

// Index of each block in the error state.
inline constexpr int kPositionIndex = 0;
inline constexpr int kAttitudeIndex = 3;
inline constexpr int kBiasIndex = 6;

struct QuaternionKfConfig {
  double gyro_noise_density = 6.5e-4;              // N_g, rad/s/√Hz (= ARW in rad/√s)
  double gyro_bias_random_walk = 5.0e-6;           // K_b, rad/s/√s
  double gravity_direction_noise_density = 0.005;  // d, rad/√Hz (vibration and residual motion)
  double gravity_mps2 = 9.80665;
  double gravity_gate_mps2 = 0.4;  // reject f when | |f| − g | exceeds it
  // Vibration of the accelerometer while driving, σ per sample (m/s²): adds (σ_vib/g)² to the
  // direction noise of each sample and widens the norm gate to at least 3 σ_vib (0: none).
  double vibration_accel_sigma_mps2 = 0.0;
  double gravity_innovation_gate = 0.0;     // reject when the innovation's NIS exceeds it; 0: off
  double distance_noise_m2_per_m = 1.0e-4;  // q_long: along-track variance per metre driven
  double lateral_noise_m2_per_m = 1.0e-4;   // q_lat
  double initial_position_sigma_m = 0.0;
  double initial_tilt_sigma_rad = 0.035;     // 2 deg, roll and pitch
  double initial_yaw_sigma_rad = 0.087;      // 5 deg
  double initial_bias_sigma_radps = 0.0017;  // 0.1 deg/s

  Status Validate() const;
};

struct GravityUpdate {
  // kSuspended: not attempted (Odometry3D: the rover is being pushed, f is not gravity).
  enum class Outcome { kApplied, kGatedNorm, kGatedInnovation, kSuspended };
  Outcome outcome = Outcome::kApplied;
  double norm_error_mps2 = 0.0;  // |f| − g
  double nis = 0.0;              // innovation' S⁻¹ innovation (3 dof)
  Eigen::Vector3d correction_rad = Eigen::Vector3d::Zero();  // δθ applied
};

struct PositionUpdate {
  bool applied = false;  // false: gated by the NIS
  double nis = 0.0;      // 3 dof
  Eigen::Vector3d innovation_m = Eigen::Vector3d::Zero();
};

struct YawUpdate {
  double innovation_rad = 0.0;
  double nis = 0.0;
  double correction_rad = 0.0;  // change of the yaw estimate
};

class QuaternionKalmanFilter {
 public:
  // TM_CHECKs config.Validate(); validate untrusted configs first.
  explicit QuaternionKalmanFilter(const QuaternionKfConfig& config = {});

  // Starts from a state and its covariance.
  void Reset(const Eigen::Quaterniond& q_map_body, const Eigen::Vector3d& p_map,
             const Eigen::Vector3d& gyro_bias_radps, const Matrix9d& covariance);
  // Starts with the configured initial sigmas (tilt and yaw in the map frame) and zero bias.
  void Reset(const Eigen::Quaterniond& q_map_body, const Eigen::Vector3d& p_map);

  // Roll and pitch that make f point along body "up", with the given yaw.
  static Eigen::Quaterniond AttitudeFromGravity(const Eigen::Vector3d& specific_force_body,
                                                double yaw_rad);

  // Gyro rate over the last dt_s and the body x speed (wheels) held over it.
  void Predict(const Eigen::Vector3d& gyro_radps, double v_mps, double dt_s);
  // specific_force_body: f with any known motion acceleration already removed. dt_s: the sample
  // interval that scales σ = d / √dt.
  GravityUpdate UpdateGravity(const Eigen::Vector3d& specific_force_body, double dt_s);
  YawUpdate UpdateYaw(double heading_rad, double sigma_rad);
  // Zero-rate update (the body at rest): the gyro reads its bias, z = ω_m = b + n,
  // n ~ N(0, σ² I); H = [0 0 I]. Returns the NIS (3 dof).
  double UpdateZeroRate(const Eigen::Vector3d& gyro_radps, double sigma_radps);
  // A position fix of a point at lever arm r (body frame), z = p + R r + n, n ~ N(0, Σ):
  // H = [I, −R̂ [r]×, 0]. Not applied when gate_nis > 0 and the NIS exceeds it.
  PositionUpdate UpdatePosition(const Eigen::Vector3d& z_map, const Eigen::Vector3d& lever_body_m,
                                const Eigen::Matrix3d& covariance_map, double gate_nis);
  // Moves the position by a displacement measured outside the filter (e.g. integrated from the
  // accelerometer) and adds its covariance (map frame) to the position block.
  void ShiftPosition(const Eigen::Vector3d& dp_map, const Eigen::Matrix3d& covariance_map);

  const Eigen::Quaterniond& attitude() const { return q_; }
  const Eigen::Vector3d& position() const { return p_; }
  const Eigen::Vector3d& gyro_bias() const { return b_; }
  const Matrix9d& covariance() const { return P_; }
  double yaw_rad() const;
  // Variance of the yaw estimate (rad²), from the attitude block.
  double YawVariance() const;
  const QuaternionKfConfig& config() const { return config_; }

 private:
  void Inject(const Vector9d& dx);

  QuaternionKfConfig config_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
  Matrix9d P_ = Matrix9d::Identity();
};

// [v]×, the cross-product matrix.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// ∂ψ/∂δθ of the yaw of R = R̂ Exp(δθ) (row vector, body-frame error).
Eigen::RowVector3d YawJacobian(const Eigen::Matrix3d& R);

}  // namespace terramesh::estimation
