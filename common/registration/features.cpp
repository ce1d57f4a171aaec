#include "common/registration/features.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "common/registration/kdtree.hpp"
#include "common/registration/parallel.hpp"

namespace terramesh::registration {
namespace {

constexpr size_t kSpacingSample = 2000;  // as IcpTarget::Build's

// Eigen-decomposition of the neighbourhood covariance (docs/registration.md §Features).
bool Pca(const Eigen::Vector3d& mean, const Eigen::Matrix3d& second_moment, double count,
         Eigen::Vector3d* normal, double* curvature) {
  const Eigen::Matrix3d cov = second_moment / count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.compute(cov);  // iterative solver: robust for nearly planar neighbourhoods
  Eigen::Vector3d l = es.eigenvalues().cwiseMax(0.0);
  const double sum = l.sum();
  if (!(sum > 0.0)) return false;
  *normal = es.eigenvectors().col(0).normalized();
  *curvature = l[0] / sum;
  return true;
}

}  // namespace

Status FeatureConfig::Validate() const {
  if (neighbors < 3) {
    return InvalidArgument("FeatureConfig.neighbors must be >= 3, got " +
                           std::to_string(neighbors));
  }
  if (!(max_neighbor_distance_m >= 0.0)) {
    return InvalidArgument("FeatureConfig.max_neighbor_distance_m must be >= 0, got " +
                           std::to_string(max_neighbor_distance_m));
  }
  if (threads < 1) {
    return InvalidArgument("FeatureConfig.threads must be >= 1, got " + std::to_string(threads));
  }
  return Status::Ok();
}

bool PlaneFit(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d* normal,
              double* curvature) {
  if (points.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const auto& p : points) m += (p - mean) * (p - mean).transpose();
  return Pca(Eigen::Vector3d::Zero(), m, static_cast<double>(points.size()), normal, curvature);
}

Result<FeatureCloud> ComputeFeatures(const std::vector<Eigen::Vector3d>& points,
                                     const Eigen::Vector3d& viewpoint, const FeatureConfig& config,
                                     FeatureStats* stats) {
  TM_RETURN_IF_ERROR(config.Validate());
  if (points.size() < 3) {
    return InvalidArgument("ComputeFeatures: need >= 3 points, got " +
                           std::to_string(points.size()));
  }
  if (!viewpoint.allFinite()) return InvalidArgument("ComputeFeatures: non-finite viewpoint");
  auto tree = PointTree::Build(points);
  if (!tree.ok()) return tree.error();
  FeatureCloud out;
  out.points = points;
  out.normals.resize(points.size());
  out.curvature.resize(points.size());
  std::vector<uint8_t> degenerate(points.size(), 0);
  const double max_d2 = config.max_neighbor_distance_m > 0.0
                            ? config.max_neighbor_distance_m * config.max_neighbor_distance_m
                            : std::numeric_limits<double>::infinity();
  const size_t k = static_cast<size_t>(config.neighbors);
  ParallelFor(points.size(), config.threads, [&](size_t i) {
    thread_local std::vector<Neighbor> nn;
    tree->Knn(points[i], k, nn);
    // Centre on the query point for numerical accuracy far from the origin.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    double count = 0.0;
    for (const auto& nb : nn) {
      if (nb.distance2 > max_d2) break;
      const Eigen::Vector3d d = points[static_cast<size_t>(nb.index)] - points[i];
      sum += d;
      m += d * d.transpose();
      count += 1.0;
    }
    Eigen::Vector3d n;
    double kc = 0.0;
    const Eigen::Vector3d view = viewpoint - points[i];
    if (count < 3.0 || !Pca(sum / count, m, count, &n, &kc)) {
      degenerate[i] = 1;
      const double len = view.norm();
      n = len > 0.0 ? Eigen::Vector3d(view / len) : Eigen::Vector3d::UnitZ();
      kc = 0.0;
    } else if (n.dot(view) < 0.0) {
      n = -n;
    }
    out.normals[i] = n;
    out.curvature[i] = kc;
  });
  // The median spacing over the sample IcpTarget::Build would take: the nearest other point is the
  // second of the k nearest (the first is the point itself, or a duplicate at distance 0).
  {
    const size_t stride = std::max<size_t>(1, points.size() / kSpacingSample);
    std::vector<double> d;
    std::vector<Neighbor> nn;
    for (size_t i = 0; i < points.size(); i += stride) {
      tree->Knn(points[i], 2, nn);
      if (nn.size() == 2) d.push_back(std::sqrt(nn[1].distance2));
    }
    if (!d.empty()) {
      auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
      std::nth_element(d.begin(), mid, d.end());
      out.median_spacing_m = *mid;
    }
  }
  if (stats != nullptr) {
    stats->points = static_cast<int64_t>(points.size());
    stats->degenerate = 0;
    for (auto d : degenerate) stats->degenerate += d;
  }
  return out;
}

}  // namespace terramesh::registration
