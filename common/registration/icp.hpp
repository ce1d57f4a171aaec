// The 7-D ICP of seed §3.1 and, under the same API, plain point-to-point and point-to-plane ICP
// (docs/registration.md §ICP). Every variant:
//   1. closest points (under D²α for the 7-D variant, Euclidean otherwise) through a k-d tree;
//   2. Zhang's (1994) statistical rejection: with μ, σ the mean and deviation of the match
//      distances below the previous threshold D_max, the next threshold is μ+3σ if μ < D,
//      μ+2σ if μ < 3D, μ+σ if μ < 6D, else the median (Zhang's ξ) — D the data resolution;
//   3. the rigid transform of the inlier pairs: closed form (SVD) for the 7-D and point-to-point
//      variants, a Gauss–Newton point-to-plane step otherwise;
//   4. apply it to the points and rotate the normals;
//   5. stop when the mean-square error falls below a threshold, stops improving, or at a cap.
// The result is data, with the health report of health.hpp at the solution.
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/registration/feature_cloud.hpp"
#include "common/registration/health.hpp"
#include "common/registration/kdtree.hpp"

namespace terramesh::registration {

enum class IcpMethod {
  kSevenD,        // seed §3.1: 7-D closest points, closed-form fit
  kPointToPoint,  // Besl & McKay 1992: the 7-D ICP with α4..7 = 0
  kPointToPlane,  // Chen & Medioni 1992: 3-D closest points, point-to-plane fit
};
std::string_view ToString(IcpMethod method);
Result<IcpMethod> ParseIcpMethod(std::string_view name);  // "icp7", "point", "plane"

// What the fit step minimises, for the 7-D variant (the others are fixed by their method).
enum class IcpObjective {
  kPointToPoint,  // the paper's closed form
  kPointToPlane,  // 7-D matching with a point-to-plane fit (docs/registration.md §ICP)
};

enum class IcpTermination {
  kMseBelowThreshold,  // converged
  kStalled,            // converged: the update and the error stopped changing
  kIterationCap,       // not converged
  kTooFewMatches,      // failed: fewer inliers than min_matches
};
std::string_view ToString(IcpTermination termination);

struct IcpConfig {
  IcpMethod method = IcpMethod::kSevenD;
  IcpObjective seven_d_objective = IcpObjective::kPointToPlane;
  // α of D²α (seed §3.1) for the 7-D variant; ignored by the others.
  double normal_weight_m2 = 0.04;    // α4..6: a normal difference of 1 (≈57°) costs 0.2 m
  double curvature_weight_m2 = 1.0;  // α7
  int32_t max_iterations = 60;
  double mse_threshold_m2 = 1e-8;  // converged when the inliers' MSE falls below
  // Stalled (converged) when the pose moves less than these from the previous iteration's, or
  // from one of the last four (a limit cycle of the matching).
  double min_update_rotation_rad = 1e-5;
  double min_update_translation_m = 1e-5;
  // Zhang 1994: D, the resolution of the data; 0 = 2 × the median point spacing of the target.
  double zhang_resolution_m = 0.0;
  double initial_max_distance_m = 10.0;  // D_max before the first iteration
  // > 0: a fixed correspondence gate instead of Zhang's adaptive D_max (what Open3D's
  // max_correspondence_distance does); the basin table compares both.
  double fixed_max_distance_m = 0.0;
  bool zhang_after_fixed = true;  // once stalled with the fixed gate, refine with Zhang's
  int64_t min_matches = 12;
  int32_t threads = 1;  // > 1: parallel closest points, the same result as serial
  // > 0: solution remapping in the point-to-plane step (rigid_fit.hpp, Zhang, Kaess & Singh 2016):
  // no motion along directions of per-point information below this (0: off).
  double remap_min_eigenvalue = 0.0;
  HealthConfig health;
  Status Validate() const;
  MetricWeights weights() const;  // α for this method
};

struct IcpResult {
  Pose3 T_target_source = Pose3::Identity();
  bool converged = false;
  IcpTermination termination = IcpTermination::kIterationCap;
  int32_t iterations = 0;
  int64_t matches = 0;  // closest-point pairs before rejection (= source size)
  int64_t inliers = 0;  // after Zhang's rejection, last iteration
  double inlier_ratio = 0.0;
  double rms_m = 0.0;           // RMS 3-D distance of the inlier pairs at the solution
  double rms_plane_m = 0.0;     // RMS point-to-plane distance of the inlier pairs
  double mse_m2 = 0.0;          // the objective's mean-square error, last iteration
  double max_distance_m = 0.0;  // Zhang's D_max, last iteration
  double resolution_m = 0.0;    // Zhang's D used
  HealthReport health;
  std::vector<double> mse_history_m2;  // per iteration, before its step
  std::vector<Pose3> pose_history;     // per iteration, T_target_source after its step
  // Per iteration, the relative decrease of the objective its step achieved on its own inlier
  // pairs, (mse before − mse after) / mse before: a change of cost that Zhang's moving gate does
  // not disturb (docs/localization.md §Convergence).
  std::vector<double> step_cost_change;
  double elapsed_s = 0.0;
};

// A target prepared once (features + k-d tree), reusable across registrations.
class IcpTarget {
 public:
  static Result<IcpTarget> Build(FeatureCloud cloud, const IcpConfig& config);
  const FeatureCloud& cloud() const { return cloud_; }
  const FeatureTree& tree() const { return tree_; }
  double median_spacing_m() const { return median_spacing_m_; }

 private:
  IcpTarget(FeatureCloud cloud, FeatureTree tree, double spacing)
      : cloud_(std::move(cloud)), tree_(std::move(tree)), median_spacing_m_(spacing) {}
  FeatureCloud cloud_;
  FeatureTree tree_;
  double median_spacing_m_ = 0.0;
};

// Aligns `source` to `target` from the initial guess. T_target_source maps source points into the
// target frame. Bad configs, empty or mismatched clouds return an Error; a registration that does
// not converge is a result (converged = false, termination says why).
Result<IcpResult> Register(const FeatureCloud& source, const IcpTarget& target,
                           const Pose3& T_target_source_init, const IcpConfig& config);
Result<IcpResult> Register(const FeatureCloud& source, const FeatureCloud& target,
                           const Pose3& T_target_source_init, const IcpConfig& config);

}  // namespace terramesh::registration
