#include "common/localization/fix_gate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

namespace terramesh::localization {
namespace {

std::string Fixed(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string Sci(double v) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.2e", v);
  return buffer;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// "name value unit > limit unit" for a failed check, in the units people read (deg for rad).
std::string Describe(const FixCheck& c) {
  const bool angle = c.unit == "rad";
  const double v = angle ? RadToDeg(c.value) : c.value;
  const double l = angle ? RadToDeg(c.limit) : c.limit;
  const std::string unit = angle ? " deg" : (c.unit.empty() ? "" : " " + c.unit);
  const bool count = c.name == "min_constrained_directions";
  const int digits = count ? 0 : (c.unit.empty() ? 3 : (angle ? 2 : 3));
  const std::string vs = Fixed(v, digits);
  const std::string ls = Fixed(l, digits);
  return c.name + ": " + vs + unit + (c.kind == FixCheck::Kind::kAtMost ? " > " : " < ") + ls +
         unit;
}

}  // namespace

std::string_view ToString(FixRefusal refusal) {
  switch (refusal) {
    case FixRefusal::kNone:
      return "none";
    case FixRefusal::kNotConverged:
      return "not_converged";
    case FixRefusal::kRmsTooHigh:
      return "rms";
    case FixRefusal::kTooFewInliers:
      return "inliers";
    case FixRefusal::kUnconstrained:
      return "unconstrained";
    case FixRefusal::kCorrectionTooLarge:
      return "correction";
    case FixRefusal::kInconsistentPosition:
      return "inconsistent_position";
    case FixRefusal::kInconsistentYaw:
      return "inconsistent_yaw";
  }
  return "?";
}

Status FixGateConfig::Validate() const {
  auto bad = [](const char* field, double v, const char* rule) {
    return InvalidArgument(std::string("FixGateConfig.") + field + ": " + std::to_string(v) + " " +
                           rule);
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (convergence_window < 1) return bad("convergence_window", convergence_window, "must be >= 1");
  if (!non_negative(converged_translation_m)) {
    return bad("converged_translation_m", converged_translation_m, "must be >= 0");
  }
  if (!non_negative(converged_rotation_rad)) {
    return bad("converged_rotation_rad", converged_rotation_rad, "must be >= 0");
  }
  if (!non_negative(converged_cost_change)) {
    return bad("converged_cost_change", converged_cost_change, "must be >= 0");
  }
  if (!positive(max_rms_m)) return bad("max_rms_m", max_rms_m, "must be > 0");
  if (!(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0)) {
    return bad("min_inlier_ratio", min_inlier_ratio, "must be in [0, 1]");
  }
  if (!(min_constraint_eigenvalue >= 0.0 && min_constraint_eigenvalue < 1.0)) {
    return bad("min_constraint_eigenvalue", min_constraint_eigenvalue, "must be in [0, 1)");
  }
  if (min_constrained_directions < 0 || min_constrained_directions > 6) {
    return bad("min_constrained_directions", min_constrained_directions, "must be in [0, 6]");
  }
  if (!positive(max_correction_m)) return bad("max_correction_m", max_correction_m, "must be > 0");
  if (!positive(max_correction_yaw_rad)) {
    return bad("max_correction_yaw_rad", max_correction_yaw_rad, "must be > 0");
  }
  if (!positive(gate_position_m)) return bad("gate_position_m", gate_position_m, "must be > 0");
  if (!non_negative(gate_position_per_m)) {
    return bad("gate_position_per_m", gate_position_per_m, "must be >= 0");
  }
  if (!positive(gate_yaw_rad)) return bad("gate_yaw_rad", gate_yaw_rad, "must be > 0");
  if (!positive(fix_position_sigma_m)) {
    return bad("fix_position_sigma_m", fix_position_sigma_m, "must be > 0");
  }
  if (!positive(fix_rotation_sigma_rad)) {
    return bad("fix_rotation_sigma_rad", fix_rotation_sigma_rad, "must be > 0");
  }
  return Status::Ok();
}

FixVerdict EvaluateFix(const LocalizationResult& result, const FixPrior& prior, double since_fix_m,
                       const FixGateConfig& config) {
  TM_CHECK(config.Validate().ok()) << config.Validate().error().message;
  const registration::IcpResult& icp = result.icp;
  const registration::HealthReport& health = icp.health;
  FixVerdict v;
  v.iterations = icp.iterations;
  v.T_map_scanner_registered = result.T_map_scanner;

  // --- Convergence: the last iterations' change of pose and of cost.
  // The window: the last iterations, never the first (its step starts from the prior, however far).
  const size_t poses = icp.pose_history.size();
  const size_t w =
      std::min(poses > 0 ? poses - 1 : 0, static_cast<size_t>(config.convergence_window));
  v.window = static_cast<int32_t>(w);
  for (size_t k = poses - w; k < poses; ++k) {
    const Pose3& past = icp.pose_history[k];
    v.window_translation_m = std::max(
        v.window_translation_m, (past.translation() - icp.T_target_source.translation()).norm());
    v.window_rotation_rad = std::max(
        v.window_rotation_rad, RotationAngleBetween(past.linear(), icp.T_target_source.linear()));
  }
  const size_t steps = icp.step_cost_change.size();
  for (size_t k = steps - std::min(steps, w); k < steps; ++k) {
    v.window_cost_change = std::max(v.window_cost_change, std::abs(icp.step_cost_change[k]));
  }
  const bool matched = icp.termination != registration::IcpTermination::kTooFewMatches;
  v.converged = matched && v.window_translation_m <= config.converged_translation_m &&
                v.window_rotation_rad <= config.converged_rotation_rad &&
                v.window_cost_change <= config.converged_cost_change;

  // --- Degeneracy (Zhang, Kaess & Singh 2016): eigen-directions of H, in the u parametrisation
  // where the matched points' information decorrelates, below the threshold are free.
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(health.information);
  const Vector6d lambda = es.eigenvalues().cwiseMax(0.0);
  v.eigenvalues = lambda;
  const Eigen::Vector3d p = prior.T_map_base.translation();
  const double L = health.lever_m > 0.0 ? health.lever_m : 1.0;
  Matrix6d A = Matrix6d::Zero();  // u = A e
  A.topLeftCorner<3, 3>().setIdentity();
  A.topRightCorner<3, 3>() = -Skew(health.centroid - p);
  A.bottomRightCorner<3, 3>() = L * Eigen::Matrix3d::Identity();
  const Matrix6d A_inv = A.inverse();
  // The remapping works in ê = B e = (δp, L_b ω), the base's displacement and rotation times the
  // matched points' RMS lever about the base, so that keeping the prior in a free direction keeps
  // the odometry's estimate of the base (§Degeneracy).
  const double L_b = std::sqrt(L * L + (health.centroid - p).squaredNorm());
  Matrix6d B = Matrix6d::Identity();
  B.bottomRightCorner<3, 3>() *= L_b;
  Eigen::Matrix<double, 6, Eigen::Dynamic> F(6, 0);
  for (int k = 0; k < 6; ++k) {
    if (health.pairs > 0 && lambda[k] >= config.min_constraint_eigenvalue) {
      ++v.constrained_directions;
      continue;
    }
    const Vector6d f_e = A_inv * es.eigenvectors().col(k);
    v.free_directions.push_back(f_e.normalized());
    F.conservativeResize(6, F.cols() + 1);
    F.col(F.cols() - 1) = B * f_e;
  }
  Matrix6d Pf = Matrix6d::Zero();  // orthogonal projector onto the free subspace of ê
  if (F.cols() > 0) {
    const Eigen::HouseholderQR<Eigen::Matrix<double, 6, Eigen::Dynamic>> qr(F);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(6, F.cols());
    Pf = Q * Q.transpose();
  }
  const Matrix6d Pc = Matrix6d::Identity() - Pf;
  static const char* kAxes[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int k = 0; k < 6; ++k) {
    if (Pf(k, k) > 0.5) v.free_axes.push_back(kAxes[k]);
  }

  // --- The degeneracy-aware correction: the constrained part of the registered one.
  const Pose3 dT = result.T_map_scanner * result.T_map_scanner_odometry.inverse();
  Vector6d e;
  e.head<3>() = dT * p - p;
  e.tail<3>() = QuaternionLog(Eigen::Quaterniond(dT.linear()));
  const Matrix6d B_inv = B.inverse();
  const Vector6d e_fix = B_inv * Pc * B * e;
  const Eigen::Matrix3d R_fix = QuaternionExp(e_fix.tail<3>()).toRotationMatrix();
  v.delta = MakePose(p + e_fix.head<3>() - R_fix * p, R_fix);
  v.T_map_base = v.delta * prior.T_map_base;
  v.T_map_scanner = v.delta * result.T_map_scanner_odometry;
  v.correction_m = v.T_map_scanner.translation() - result.T_map_scanner_odometry.translation();
  v.correction_yaw_rad = WrapAngle(YawOf(v.T_map_scanner) - YawOf(result.T_map_scanner_odometry));

  // --- The covariance: the prior's error in the free directions, the fix's in the others.
  // Filter errors f = (δp, δθ body) and ê = B G f with G = diag(I, R_map_base).
  Matrix6d G = Matrix6d::Identity();
  G.bottomRightCorner<3, 3>() = prior.T_map_base.linear();
  const Matrix6d BG = B * G;
  const Matrix6d BG_inv = G.transpose() * B_inv;
  v.keep = BG_inv * Pf * BG;
  Vector6d fix_variance;  // ê
  fix_variance.head<3>().setConstant(config.fix_position_sigma_m * config.fix_position_sigma_m);
  fix_variance.tail<3>().setConstant(std::pow(L_b * config.fix_rotation_sigma_rad, 2));
  v.added = BG_inv * Pc * fix_variance.asDiagonal() * Pc * BG_inv.transpose();
  v.added = 0.5 * (v.added + v.added.transpose()).eval();
  v.covariance = v.keep * prior.covariance * v.keep.transpose() + v.added;
  v.covariance = 0.5 * (v.covariance + v.covariance.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pos(v.covariance.topLeftCorner<3, 3>());
  v.position_sigma_m = std::sqrt(std::max(0.0, pos.eigenvalues()[2]));
  const Eigen::Vector3d z_body = v.T_map_base.linear().transpose() * Eigen::Vector3d::UnitZ();
  v.yaw_sigma_rad =
      std::sqrt(std::max(0.0, z_body.dot(v.covariance.bottomRightCorner<3, 3>() * z_body)));

  // --- The verdict, in the order the checks are judged.
  using K = FixCheck::Kind;
  const double horizontal_m = v.correction_m.head<2>().norm();
  const double gate_m =
      config.gate_position_m + config.gate_position_per_m * std::max(0.0, since_fix_m);
  const double yaw = std::abs(v.correction_yaw_rad);
  struct Judged {
    FixCheck check;
    FixRefusal refusal;
  };
  const Judged judged[] = {
      {{"converged_translation_m", K::kAtMost, v.window_translation_m,
        config.converged_translation_m, "m"},
       FixRefusal::kNotConverged},
      {{"converged_rotation_rad", K::kAtMost, v.window_rotation_rad, config.converged_rotation_rad,
        "rad"},
       FixRefusal::kNotConverged},
      {{"converged_cost_change", K::kAtMost, v.window_cost_change, config.converged_cost_change,
        ""},
       FixRefusal::kNotConverged},
      {{"max_rms_m", K::kAtMost, icp.rms_m, config.max_rms_m, "m"}, FixRefusal::kRmsTooHigh},
      {{"min_inlier_ratio", K::kAtLeast, icp.inlier_ratio, config.min_inlier_ratio, ""},
       FixRefusal::kTooFewInliers},
      {{"min_constrained_directions", K::kAtLeast, static_cast<double>(v.constrained_directions),
        static_cast<double>(config.min_constrained_directions), ""},
       FixRefusal::kUnconstrained},
      {{"max_correction_m", K::kAtMost, v.correction_m.norm(), config.max_correction_m, "m"},
       FixRefusal::kCorrectionTooLarge},
      {{"max_correction_yaw_rad", K::kAtMost, yaw, config.max_correction_yaw_rad, "rad"},
       FixRefusal::kCorrectionTooLarge},
      {{"gate_position_m", K::kAtMost, horizontal_m, gate_m, "m"},
       FixRefusal::kInconsistentPosition},
      {{"gate_yaw_rad", K::kAtMost, yaw, config.gate_yaw_rad, "rad"}, FixRefusal::kInconsistentYaw},
  };
  for (const Judged& j : judged) {
    FixCheck c = j.check;
    c.passed = c.kind == K::kAtMost ? c.value <= c.limit : c.value >= c.limit;
    if (c.name == "converged_translation_m" && !matched) c.passed = false;
    if (!c.passed && v.refusal == FixRefusal::kNone) {
      v.refusal = j.refusal;
      v.reason = Describe(c);
      if (!matched) v.reason = "too few matches (" + std::to_string(icp.inliers) + " inliers)";
      if (j.refusal == FixRefusal::kInconsistentPosition) {
        v.reason += " after " + Fixed(since_fix_m, 1) + " m driven";
      }
    }
    v.checks.push_back(c);
  }
  v.accepted = v.refusal == FixRefusal::kNone;
  std::string free = v.free_axes.empty() ? "none" : "";
  for (size_t k = 0; k < v.free_axes.size(); ++k) free += (k ? ", " : "") + v.free_axes[k];
  const std::string figures =
      "RMS " + Fixed(icp.rms_m, 3) + " m, inliers " + Fixed(icp.inlier_ratio, 2) + ", " +
      std::to_string(icp.iterations) + " it. (last " + std::to_string(v.window) + " within " +
      Fixed(1e3 * v.window_translation_m, 1) + " mm, " + Fixed(RadToDeg(v.window_rotation_rad), 3) +
      " deg), " + std::to_string(v.constrained_directions) + "/6 constrained (lambda_min " +
      Sci(lambda[0]) + "), free: " + free + "; sigma " + Fixed(v.position_sigma_m, 3) + " m, " +
      Fixed(RadToDeg(v.yaw_sigma_rad), 2) + " deg";
  v.summary = (v.accepted ? "ok: " : "refused: " + v.reason + "; ") + figures;
  return v;
}

}  // namespace terramesh::localization
