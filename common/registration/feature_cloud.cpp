#include "common/registration/feature_cloud.hpp"

#include "common/core/check.hpp"

namespace terramesh::registration {

FeatureCloud TransformCloud(const FeatureCloud& cloud, const Pose3& T) {
  FeatureCloud out;
  out.points.reserve(cloud.size());
  for (const auto& p : cloud.points) out.points.push_back(T * p);
  out.normals.reserve(cloud.normals.size());
  const Eigen::Matrix3d R = T.linear();
  for (const auto& n : cloud.normals) out.normals.push_back(R * n);
  out.curvature = cloud.curvature;
  out.median_spacing_m = cloud.median_spacing_m;  // rigid motions keep distances
  return out;
}

FeatureCloud Subsample(const FeatureCloud& cloud, size_t stride) {
  TM_CHECK(stride >= 1) << "stride=" << stride;
  FeatureCloud out;
  const bool has_n = cloud.normals.size() == cloud.size();
  const bool has_k = cloud.curvature.size() == cloud.size();
  for (size_t i = 0; i < cloud.size(); i += stride) {
    out.points.push_back(cloud.points[i]);
    if (has_n) out.normals.push_back(cloud.normals[i]);
    if (has_k) out.curvature.push_back(cloud.curvature[i]);
  }
  return out;
}

void Append(FeatureCloud& a, const FeatureCloud& b) {
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  a.curvature.insert(a.curvature.end(), b.curvature.begin(), b.curvature.end());
  a.median_spacing_m = 0.0;
}

}  // namespace terramesh::registration
