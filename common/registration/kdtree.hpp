// k-d trees for the closest-point searches of registration, over nanoflann (Debian
// libnanoflann-dev). The 7-D search uses the weighted metric of seed §3.1,
//   D²α(p, q) = Σ αi (λpi − λqi)²,
// as a plain L2 search on coordinates scaled by √αi (docs/registration.md §k-d tree). When the
// normal and curvature weights are both zero the tree is built in 3-D.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/registration/feature_cloud.hpp"

namespace terramesh::registration {

// α of seed §3.1 Eq. D²α, with α1 = α2 = α3 = 1 so D²α is in m².
struct MetricWeights {
  double normal_weight_m2 = 0.0;     // α4 = α5 = α6
  double curvature_weight_m2 = 0.0;  // α7
  bool is_3d() const { return normal_weight_m2 == 0.0 && curvature_weight_m2 == 0.0; }
};

struct Neighbor {
  int32_t index = -1;
  double distance2 = 0.0;  // D²α (m²); squared Euclidean distance for the 3-D trees
};

// The closest point of a FeatureCloud under D²α.
class FeatureTree {
 public:
  // Copies the scaled coordinates; the cloud need not outlive the tree. Fails on an empty cloud,
  // mismatched sizes, negative weights or non-finite values (naming the index). Above 4096 points
  // the tree is two nanoflann trees over the halves split at the median of the widest
  // coordinate, built on up to `threads` threads (the same tree for any thread count).
  static Result<FeatureTree> Build(const FeatureCloud& cloud, const MetricWeights& weights,
                                   int threads = 1);
  FeatureTree(FeatureTree&&) noexcept;
  FeatureTree& operator=(FeatureTree&&) noexcept;
  ~FeatureTree();

  // Exact nearest neighbour (nanoflann with eps = 0). Thread-safe (const).
  Neighbor Nearest(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                   double curvature) const;
  // The nearest within D²α <= max_distance2, starting from a hint, a point of the tree (e.g. the
  // previous ICP iteration's match; < 0: none): the search is bounded from the first node by the
  // smaller of the two, which prunes most of the tree. Exact: Nearest's result whenever that lies
  // within max_distance2 (exact ties go to the hint); otherwise {hint, +infinity}.
  Neighbor Nearest(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double curvature,
                   int32_t hint, double max_distance2) const;
  size_t size() const;
  int dimension() const;  // 3 or 7
  const MetricWeights& weights() const;

  class Impl;

 private:
  explicit FeatureTree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The oracle: a linear scan under the same metric (ties: lowest index).
Neighbor BruteForceNearest(const FeatureCloud& cloud, const MetricWeights& weights,
                           const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                           double curvature);
double WeightedDistance2(const MetricWeights& weights, const Eigen::Vector3d& p_a,
                         const Eigen::Vector3d& n_a, double k_a, const Eigen::Vector3d& p_b,
                         const Eigen::Vector3d& n_b, double k_b);

// A 3-D Euclidean tree over points: k nearest and radius searches (normals, spin images).
class PointTree {
 public:
  static Result<PointTree> Build(const std::vector<Eigen::Vector3d>& points);
  PointTree(PointTree&&) noexcept;
  PointTree& operator=(PointTree&&) noexcept;
  ~PointTree();

  // Up to k nearest, sorted by distance; clears `out`.
  void Knn(const Eigen::Vector3d& query, size_t k, std::vector<Neighbor>& out) const;
  // All within radius_m, sorted by distance; clears `out`.
  void Radius(const Eigen::Vector3d& query, double radius_m, std::vector<Neighbor>& out) const;
  Neighbor Nearest(const Eigen::Vector3d& query) const;
  size_t size() const;

  class Impl;

 private:
  explicit PointTree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramesh::registration
