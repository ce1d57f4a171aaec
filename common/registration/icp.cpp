#include "common/registration/icp.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "common/registration/parallel.hpp"
#include "common/registration/rigid_fit.hpp"

namespace terramesh::registration {
namespace {

// Zhang 1994 §4.2 (docs/registration.md §Rejection): the next D_max from the statistics of the
// distances below the previous one.
double ZhangThreshold(const std::vector<double>& d, double d_max_prev, double resolution) {
  double sum = 0.0, sum2 = 0.0;
  int64_t n = 0;
  std::vector<double> kept;
  kept.reserve(d.size());
  for (double v : d) {
    if (v < d_max_prev) {
      sum += v;
      sum2 += v * v;
      ++n;
      kept.push_back(v);
    }
  }
  if (n == 0) return d_max_prev;
  const double mu = sum / static_cast<double>(n);
  const double sigma = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mu * mu));
  if (mu < resolution) return mu + 3.0 * sigma;
  if (mu < 3.0 * resolution) return mu + 2.0 * sigma;
  if (mu < 6.0 * resolution) return mu + sigma;
  // ξ: Zhang takes the valley of the distance histogram; we take the median (§Rejection).
  auto mid = kept.begin() + static_cast<std::ptrdiff_t>(kept.size() / 2);
  std::nth_element(kept.begin(), mid, kept.end());
  return *mid;
}

double MedianSpacing(const FeatureCloud& cloud, const FeatureTree& tree) {
  // Spacing from a deterministic sample of up to 2000 points: distance to the nearest other point.
  auto pt = PointTree::Build(cloud.points);
  if (!pt.ok() || cloud.size() < 2) return 0.0;
  (void)tree;
  const size_t stride = std::max<size_t>(1, cloud.size() / 2000);
  std::vector<double> d;
  std::vector<Neighbor> nn;
  for (size_t i = 0; i < cloud.size(); i += stride) {
    pt->Knn(cloud.points[i], 2, nn);
    if (nn.size() == 2) d.push_back(std::sqrt(nn[1].distance2));
  }
  if (d.empty()) return 0.0;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

Status CheckCloud(const FeatureCloud& c, const char* what, bool need_normals) {
  if (c.empty()) return InvalidArgument(std::string(what) + ": empty cloud");
  if (need_normals && (c.normals.size() != c.size() || c.curvature.size() != c.size())) {
    return InvalidArgument(std::string(what) + ": needs one normal and one curvature per point (" +
                           std::to_string(c.size()) + " points, " +
                           std::to_string(c.normals.size()) + " normals, " +
                           std::to_string(c.curvature.size()) + " curvatures)");
  }
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite()) {
      return InvalidArgument(std::string(what) + ": non-finite point " + std::to_string(i));
    }
  }
  return Status::Ok();
}

}  // namespace

std::string_view ToString(IcpMethod method) {
  switch (method) {
    case IcpMethod::kSevenD:
      return "icp7";
    case IcpMethod::kPointToPoint:
      return "point";
    case IcpMethod::kPointToPlane:
      return "plane";
  }
  return "?";
}

Result<IcpMethod> ParseIcpMethod(std::string_view name) {
  if (name == "icp7") return IcpMethod::kSevenD;
  if (name == "point") return IcpMethod::kPointToPoint;
  if (name == "plane") return IcpMethod::kPointToPlane;
  return InvalidArgument("method: expected icp7, point or plane, got '" + std::string(name) + "'");
}

std::string_view ToString(IcpTermination t) {
  switch (t) {
    case IcpTermination::kMseBelowThreshold:
      return "mse_below_threshold";
    case IcpTermination::kStalled:
      return "stalled";
    case IcpTermination::kIterationCap:
      return "iteration_cap";
    case IcpTermination::kTooFewMatches:
      return "too_few_matches";
  }
  return "?";
}

Status IcpConfig::Validate() const {
  auto bad = [](const char* field, double v) {
    return InvalidArgument(std::string("IcpConfig.") + field + ": bad value " + std::to_string(v));
  };
  if (!(normal_weight_m2 >= 0.0) || !std::isfinite(normal_weight_m2)) {
    return bad("normal_weight_m2", normal_weight_m2);
  }
  if (!(curvature_weight_m2 >= 0.0) || !std::isfinite(curvature_weight_m2)) {
    return bad("curvature_weight_m2", curvature_weight_m2);
  }
  if (max_iterations < 1) return bad("max_iterations", max_iterations);
  if (!(mse_threshold_m2 >= 0.0)) return bad("mse_threshold_m2", mse_threshold_m2);
  if (!(min_update_rotation_rad >= 0.0)) {
    return bad("min_update_rotation_rad", min_update_rotation_rad);
  }
  if (!(min_update_translation_m >= 0.0)) {
    return bad("min_update_translation_m", min_update_translation_m);
  }
  if (!(zhang_resolution_m >= 0.0)) return bad("zhang_resolution_m", zhang_resolution_m);
  if (!(initial_max_distance_m > 0.0)) return bad("initial_max_distance_m", initial_max_distance_m);
  if (!(fixed_max_distance_m >= 0.0)) return bad("fixed_max_distance_m", fixed_max_distance_m);
  if (min_matches < 6) return bad("min_matches", static_cast<double>(min_matches));
  if (threads < 1) return bad("threads", threads);
  if (!(remap_min_eigenvalue >= 0.0 && remap_min_eigenvalue < 1.0)) {
    return bad("remap_min_eigenvalue", remap_min_eigenvalue);
  }
  return Status::Ok();
}

MetricWeights IcpConfig::weights() const {
  if (method == IcpMethod::kSevenD) return {normal_weight_m2, curvature_weight_m2};
  return {0.0, 0.0};
}

Result<IcpTarget> IcpTarget::Build(FeatureCloud cloud, const IcpConfig& config) {
  TM_RETURN_IF_ERROR(config.Validate());
  TM_RETURN_IF_ERROR(CheckCloud(cloud, "target", config.method != IcpMethod::kPointToPoint));
  auto tree = FeatureTree::Build(cloud, config.weights());
  if (!tree.ok()) return tree.error();
  const double spacing = MedianSpacing(cloud, *tree);
  return IcpTarget(std::move(cloud), std::move(tree).value(), spacing);
}

Result<IcpResult> Register(const FeatureCloud& source, const FeatureCloud& target,
                           const Pose3& T_target_source_init, const IcpConfig& config) {
  auto t = IcpTarget::Build(target, config);
  if (!t.ok()) return t.error();
  return Register(source, *t, T_target_source_init, config);
}

Result<IcpResult> Register(const FeatureCloud& source, const IcpTarget& target,
                           const Pose3& T_target_source_init, const IcpConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  TM_RETURN_IF_ERROR(config.Validate());
  const bool seven = config.method == IcpMethod::kSevenD;
  TM_RETURN_IF_ERROR(CheckCloud(source, "source", seven));
  const MetricWeights w = config.weights();
  const MetricWeights tw = target.tree().weights();
  if (w.normal_weight_m2 != tw.normal_weight_m2 ||
      w.curvature_weight_m2 != tw.curvature_weight_m2) {
    return InvalidArgument(
        "Register: the target tree was built with other weights than the config");
  }
  const bool plane_fit = config.method == IcpMethod::kPointToPlane ||
                         (seven && config.seven_d_objective == IcpObjective::kPointToPlane);
  const FeatureCloud& tc = target.cloud();
  if (plane_fit && tc.normals.size() != tc.size()) {
    return InvalidArgument("Register: point-to-plane needs target normals");
  }
  const bool have_target_normals = tc.normals.size() == tc.size();

  IcpResult res;
  res.resolution_m =
      config.zhang_resolution_m > 0.0 ? config.zhang_resolution_m : 2.0 * target.median_spacing_m();
  if (!(res.resolution_m > 0.0)) res.resolution_m = 0.01;
  const size_t n = source.size();
  const bool has_src_normals = source.normals.size() == n;
  Pose3 T = T_target_source_init;
  double d_max = config.initial_max_distance_m;
  std::vector<Neighbor> nn(n);
  std::vector<double> dist(n);
  std::vector<Eigen::Vector3d> x(n);
  std::vector<Eigen::Vector3d> xi, qi, ni;
  xi.reserve(n);
  qi.reserve(n);
  ni.reserve(n);

  auto match = [&](const Pose3& pose) {
    const Eigen::Matrix3d R = pose.linear();
    ParallelFor(n, config.threads, [&](size_t i) {
      x[i] = pose * source.points[i];
      const Eigen::Vector3d nrm =
          has_src_normals ? Eigen::Vector3d(R * source.normals[i]) : Eigen::Vector3d::Zero();
      nn[i] = target.tree().Nearest(x[i], nrm, seven ? source.curvature[i] : 0.0);
      dist[i] = std::sqrt(nn[i].distance2);
    });
  };
  auto collect = [&](double threshold) {
    xi.clear();
    qi.clear();
    ni.clear();
    for (size_t i = 0; i < n; ++i) {
      if (dist[i] > threshold) continue;
      const size_t j = static_cast<size_t>(nn[i].index);
      xi.push_back(x[i]);
      qi.push_back(tc.points[j]);
      if (have_target_normals) ni.push_back(tc.normals[j]);
    }
  };
  auto mse_of = [&]() {
    double s = 0.0;
    for (size_t i = 0; i < xi.size(); ++i) {
      const double r = plane_fit ? ni[i].dot(xi[i] - qi[i]) : (xi[i] - qi[i]).squaredNorm();
      s += plane_fit ? r * r : r;
    }
    return xi.empty() ? 0.0 : s / static_cast<double>(xi.size());
  };

  res.termination = IcpTermination::kIterationCap;
  std::array<Pose3, 4> recent;
  recent.fill(T);
  // Two phases when a fixed gate is set: the fixed gate until stalled, then Zhang's adaptive
  // rejection from D_max = the gate (docs/registration.md §Rejection).
  bool fixed_phase = config.fixed_max_distance_m > 0.0;
  if (fixed_phase) d_max = config.fixed_max_distance_m;
  for (int32_t it = 0; it < config.max_iterations; ++it) {
    match(T);
    // Non-increasing: as the registration improves the distances shrink; letting D_max grow back
    // makes Zhang's three regimes cycle around μ ≈ D (docs/registration.md §Rejection).
    d_max = fixed_phase ? config.fixed_max_distance_m
                        : std::min(d_max, ZhangThreshold(dist, d_max, res.resolution_m));
    collect(d_max);
    res.iterations = it + 1;
    if (static_cast<int64_t>(xi.size()) < config.min_matches) {
      res.termination = IcpTermination::kTooFewMatches;
      break;
    }
    const double mse = mse_of();
    res.mse_history_m2.push_back(mse);
    if (mse < config.mse_threshold_m2) {
      res.termination = IcpTermination::kMseBelowThreshold;
      break;
    }
    const Pose3 dT = plane_fit ? PointToPlaneStep(xi, qi, ni, config.remap_min_eigenvalue)
                               : FitRigidPointToPoint(xi, qi);
    T = dT * T;
    res.pose_history.push_back(T);
    {
      double after = 0.0;
      for (size_t i = 0; i < xi.size(); ++i) {
        const Eigen::Vector3d moved = dT * xi[i];
        const double r = plane_fit ? ni[i].dot(moved - qi[i]) : (moved - qi[i]).squaredNorm();
        after += plane_fit ? r * r : r;
      }
      after /= static_cast<double>(xi.size());
      res.step_cost_change.push_back(mse > 0.0 ? (mse - after) / mse : 0.0);
    }
    // Stalled: the update vanished, or the pose returned to one of the last few (a limit cycle
    // of the discrete matching, which no further iteration resolves).
    bool stalled = false;
    for (const Pose3& past : recent) {
      const Pose3 d = past.inverse() * T;
      if (Eigen::AngleAxisd(d.linear()).angle() < config.min_update_rotation_rad &&
          d.translation().norm() < config.min_update_translation_m) {
        stalled = true;
      }
    }
    if (stalled && fixed_phase && config.zhang_after_fixed) {
      fixed_phase = false;
      recent.fill(T);
      continue;
    }
    if (stalled) {
      res.termination = IcpTermination::kStalled;
      break;
    }
    recent[static_cast<size_t>(it) % recent.size()] = T;
  }
  // The final statistics and the health report at the solution T.
  match(T);
  collect(d_max);
  res.T_target_source = T;
  res.matches = static_cast<int64_t>(n);
  res.inliers = static_cast<int64_t>(xi.size());
  res.inlier_ratio = n > 0 ? static_cast<double>(xi.size()) / static_cast<double>(n) : 0.0;
  res.max_distance_m = d_max;
  res.mse_m2 = mse_of();
  double s3 = 0.0, sp = 0.0;
  for (size_t i = 0; i < xi.size(); ++i) {
    s3 += (xi[i] - qi[i]).squaredNorm();
    if (have_target_normals) {
      const double r = ni[i].dot(xi[i] - qi[i]);
      sp += r * r;
    }
  }
  if (!xi.empty()) {
    res.rms_m = std::sqrt(s3 / static_cast<double>(xi.size()));
    res.rms_plane_m = std::sqrt(sp / static_cast<double>(xi.size()));
  }
  if (have_target_normals) res.health = ComputeHealth(xi, ni, config.health);
  res.converged = res.termination == IcpTermination::kMseBelowThreshold ||
                  res.termination == IcpTermination::kStalled;
  res.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace terramesh::registration
