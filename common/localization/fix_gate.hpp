// The fix gate (docs/localization.md): whether a scan-to-map registration is a fix the rover may
// apply, judged by the fit and not by the iteration count, and the degeneracy-aware fix it applies
// (Zhang, Kaess & Singh, ICRA 2016, "On degeneracy of optimization-based state estimation
// problems": in the directions the scan does not constrain the prior is kept, only the others are
// corrected, and the covariance says so).
//
// The correction is parametrised as e = (δp, ω): δp the displacement of the rover's base (map
// frame, m), ω the rotation vector of the map-frame rotation about the base (rad), so that the
// corrected pose is T_fix = ΔT(e) T_prior with ΔT(x) = Exp(ω) (x − p) + p + δp, p the prior base
// position. The registration's health (registration/health.hpp) measures the information of the
// matched points in u = A e = (δc, L ω), the displacement of their centroid c and the rotation
// times their RMS lever L:  A = [[I, −[c − p]×], [0, L I]].
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/localization/localizer.hpp"

namespace terramesh::localization {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct FixGateConfig {
  // Convergence, judged on the last `convergence_window` iterations of the ICP (or all but the
  // first if it ran fewer: the first step starts from the prior), whatever made it stop: the pose
  // after each of them lies within these of the final pose, and none of their steps lowered the
  // cost (the mean-square residual of its inlier pairs) by more than this fraction.
  int32_t convergence_window = 5;
  double converged_translation_m = 0.005;
  double converged_rotation_rad = DegToRad(0.05);
  double converged_cost_change = 0.05;
  // The fit: the inliers' RMS 3-D distance and their share of the scan points.
  double max_rms_m = 0.25;
  double min_inlier_ratio = 0.3;
  // Degeneracy: an eigen-direction of the per-point information H (registration/health.hpp) whose
  // eigenvalue is below this is not constrained by the scan. For a translation along v the
  // eigenvalue is the mean of (n_i · v)², the squared sine of the matched surface's tilt against
  // v: 3e-3 is a surface tilted by 3.1° RMS. A fix with fewer constrained directions is refused.
  double min_constraint_eigenvalue = 3e-3;
  int32_t min_constrained_directions = 1;
  // The distance moved from the prior (after the degeneracy-aware remapping, at the scanner):
  // absolute caps, and the innovation gate against the odometry's drift since the last fix,
  // gate_position_m + gate_position_per_m × (distance driven since it), horizontal; and against
  // the heading the compass sets at every stop (0.5° white + 0.5° residual deviation, docs/sim.md
  // §Compass): 2° is three of their combined sigmas.
  double max_correction_m = 5.0;
  double max_correction_yaw_rad = DegToRad(20.0);
  double gate_position_m = 0.5;
  double gate_position_per_m = 0.05;
  double gate_yaw_rad = DegToRad(2.0);
  // The fix's error in the constrained directions: the registration's error modelled about the
  // matched points' centroid, where translation and rotation decorrelate, as isotropic
  // fix_position_sigma_m for the centroid's displacement and fix_rotation_sigma_rad for the
  // rotation; the remapping keeps its constrained part. At the base a rotation error adds its
  // lever: 0.1 deg at 15 m is 2.6 cm.
  double fix_position_sigma_m = 0.05;
  double fix_rotation_sigma_rad = DegToRad(0.1);

  // Names the first bad field ("FixGateConfig.max_rms_m: -1 must be > 0").
  Status Validate() const;
};

enum class FixRefusal {
  kNone,
  kNotConverged,
  kRmsTooHigh,
  kTooFewInliers,
  kUnconstrained,
  kCorrectionTooLarge,
  kInconsistentPosition,
  kInconsistentYaw,
};
std::string_view ToString(FixRefusal refusal);  // "none", "not_converged", "rms", ...

// One threshold of the verdict: passed = value <= limit (kAtMost) or value >= limit (kAtLeast).
struct FixCheck {
  enum class Kind { kAtMost, kAtLeast };
  std::string name;  // the config field: "max_rms_m", "min_inlier_ratio", ...
  Kind kind = Kind::kAtMost;
  double value = 0.0;
  double limit = 0.0;
  std::string unit;  // "m", "rad", "" (a ratio or a count)
  bool passed = false;
};

// The odometry's estimate the fix corrects: the base pose when the scan was taken and its
// covariance, ordered (δp [m] map frame, δθ [rad] body frame) as estimation::EstimatedPose.
struct FixPrior {
  Pose3 T_map_base = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Zero();
};

struct FixVerdict {
  bool accepted = false;
  FixRefusal refusal = FixRefusal::kNone;
  std::string reason;   // the first failed check with its value and limit; empty when accepted
  std::string summary;  // one line: "ok: ..." or "refused: ..." with the figures
  std::vector<FixCheck> checks;  // every threshold, in the order they are judged

  // Convergence over the window.
  bool converged = false;
  int32_t iterations = 0;
  int32_t window = 0;                 // iterations judged
  double window_translation_m = 0.0;  // the largest move from the final pose within the window
  double window_rotation_rad = 0.0;
  double window_cost_change = 0.0;  // the largest relative cost decrease of a step in the window

  // Degeneracy (u parametrisation, ascending).
  Vector6d eigenvalues = Vector6d::Zero();
  int32_t constrained_directions = 0;
  std::vector<Vector6d> free_directions;  // unit, e parametrisation (δp, ω)
  // Which axes the free directions span: translations of the matched points along map x, y, z and
  // rotations about map x, y, z through their centroid ("roll", "pitch", "yaw"), each named when
  // more than half of it lies in the free subspace.
  std::vector<std::string> free_axes;

  // The degeneracy-aware fix: T_fix = delta × T_prior (and the scanner pose likewise).
  Pose3 delta = Pose3::Identity();
  Pose3 T_map_base = Pose3::Identity();
  Pose3 T_map_scanner = Pose3::Identity();
  Pose3 T_map_scanner_registered = Pose3::Identity();      // the ICP's, before the remapping
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();  // scanner position change, map frame
  double correction_yaw_rad = 0.0;

  // The fix's covariance (δp map, δθ body), and how the prior's maps into it: with f the prior's
  // error and g the fix's, the corrected error is keep · f + g, Cov(g) = added. The degenerate
  // directions keep the prior's error (keep = I there), the constrained ones get the fix's.
  Matrix6d keep = Matrix6d::Identity();
  Matrix6d added = Matrix6d::Zero();
  Matrix6d covariance = Matrix6d::Zero();  // keep · prior · keepᵀ + added
  // The weakest direction of the fix: sqrt of the largest eigenvalue of the position block, and
  // the yaw sigma (about map z).
  double position_sigma_m = 0.0;
  double yaw_sigma_rad = 0.0;
};

// since_fix_m: odometry distance driven since the last applied fix (the innovation gate).
// TM_CHECKs config.Validate() (validate once at the boundary).
FixVerdict EvaluateFix(const LocalizationResult& result, const FixPrior& prior, double since_fix_m,
                       const FixGateConfig& config = {});

}  // namespace terramesh::localization
