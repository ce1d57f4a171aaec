// A point cloud with the per-point geometric primitives of the 7-D ICP (seed §3.1): the unit
// normal and the change of curvature K = λ0 / (λ0 + λ1 + λ2) [Pauly et al. 2002], so each point is
// λ = (x, y, z, nx, ny, nz, K) in R^7 (docs/registration.md §Features).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "common/core/pose.hpp"

namespace terramesh::registration {

struct FeatureCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // unit, oriented toward the sensor
  std::vector<double> curvature;         // K in [0, 1/3]
  // The median distance from a point to its nearest other point over the sample i = 0, s, 2s, ...
  // with s = max(1, size / 2000) (Zhang's data resolution, icp.hpp); 0 when not known.
  // ComputeFeatures fills it (it finds the neighbours anyway); TransformCloud keeps it; Subsample
  // and Append reset it. A cloud edited by hand must reset it.
  double median_spacing_m = 0.0;

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

// p -> T p, n -> R n, K unchanged (K is invariant to rigid motion, seed §3.1).
FeatureCloud TransformCloud(const FeatureCloud& cloud, const Pose3& T);
// Keeps every `stride`-th point (stride >= 1), in order.
FeatureCloud Subsample(const FeatureCloud& cloud, size_t stride);
// Appends b to a.
void Append(FeatureCloud& a, const FeatureCloud& b);

}  // namespace terramesh::registration
