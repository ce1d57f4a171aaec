// Closed-form and linearised rigid fits used by the ICP variants (docs/registration.md §Fit).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/core/pose.hpp"

namespace terramesh::registration {

// argmin_{R,t} Σ |R a_i + t − b_i|² by SVD of the cross-covariance (Arun 1987; equivalent to the
// quaternion closed form of Besl & McKay 1992 / Zhang 1994, seed §3.1). Requires >= 3 pairs with
// non-collinear a (TM_CHECK on sizes; a degenerate set gives the best rotation SVD can return).
Pose3 FitRigidPointToPoint(const std::vector<Eigen::Vector3d>& a,
                           const std::vector<Eigen::Vector3d>& b);

// One Gauss–Newton step of point-to-plane ICP (Chen & Medioni 1992; Low 2004): with residuals
// r_i = n_i · (x_i − q_i), the small motion x -> c + exp([ω]×)(x − c) + δ about the centroid c of
// the x_i minimising Σ (n_i · (x_i + ω × (x_i − c) + δ − q_i))², returned as the exact rigid
// transform it parameterises. Rank-deficient systems are solved in the least-norm sense.
// remap_min_eigenvalue > 0: Zhang, Kaess & Singh's (ICRA 2016) solution remapping — the step's
// components along eigen-directions of the per-point, lever-scaled information (health.hpp) whose
// eigenvalue is below it are dropped, so the iteration does not wander where the data are silent.
Pose3 PointToPlaneStep(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& q,
                       const std::vector<Eigen::Vector3d>& n_q, double remap_min_eigenvalue = 0.0);

// The two fits from their sums, for callers that accumulate them themselves (the ICP, in parallel
// blocks). Point-to-point: the centroids and Σ (a_i − ā)(b_i − b̄)ᵀ. Point-to-plane: about the
// centroid c of the x_i, H = Σ J_i J_iᵀ and g = Σ J_i r_i with J_i = [(x_i − c) × n_i ; n_i], and
// Σ |x_i − c|² over the `count` pairs (the lever of the remapping).
Pose3 FitRigidFromMoments(const Eigen::Vector3d& mean_a, const Eigen::Vector3d& mean_b,
                          const Eigen::Matrix3d& cross_covariance);
struct PointToPlaneSystem {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double spread_m2 = 0.0;  // Σ |x_i − c|²
  int64_t count = 0;
  // Adds another part's sums (the centroid is the caller's).
  PointToPlaneSystem& operator+=(const PointToPlaneSystem& o) {
    H += o.H;
    g += o.g;
    spread_m2 += o.spread_m2;
    count += o.count;
    return *this;
  }
};
// step: if given, the solved (ω, δ) (after the remapping).
Pose3 SolvePointToPlane(const PointToPlaneSystem& system, double remap_min_eigenvalue = 0.0,
                        Eigen::Matrix<double, 6, 1>* step = nullptr);

}  // namespace terramesh::registration
