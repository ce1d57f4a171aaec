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

// Deterministic parallel sums: the items are cut into fixed blocks of kBlock, each block summed in
// order, the blocks' partial sums added in order, so the result is the same for any thread count.
constexpr size_t kBlock = 1024;

template <class Partial, class Fn>
Partial BlockReduce(size_t n, int threads, Fn&& fn) {
  const size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<Partial> parts(blocks);
  ParallelFor(blocks, threads, [&](size_t b) {
    Partial p;
    const size_t end = std::min(n, (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) fn(p, i);
    parts[b] = p;
  });
  Partial total;
  for (const Partial& p : parts) total += p;
  return total;
}

struct VectorSum {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  VectorSum& operator+=(const VectorSum& o) {
    value += o.value;
    return *this;
  }
};

// Zhang's statistics of the match distances below the previous D_max.
struct ZhangStats {
  double sum = 0.0, sum2 = 0.0;
  int64_t n = 0;
  void Add(double d) {
    sum += d;
    sum2 += d * d;
    ++n;
  }
  ZhangStats& operator+=(const ZhangStats& o) {
    sum += o.sum;
    sum2 += o.sum2;
    n += o.n;
    return *this;
  }
};

// Zhang 1994 §4.2 (docs/registration.md §Rejection): the next D_max from the statistics of the
// distances d below the previous one.
double ZhangThreshold(const ZhangStats& s, const std::vector<double>& d, double d_max_prev,
                      double resolution) {
  if (s.n == 0) return d_max_prev;
  const double mu = s.sum / static_cast<double>(s.n);
  const double sigma = std::sqrt(std::max(0.0, s.sum2 / static_cast<double>(s.n) - mu * mu));
  if (mu < resolution) return mu + 3.0 * sigma;
  if (mu < 3.0 * resolution) return mu + 2.0 * sigma;
  if (mu < 6.0 * resolution) return mu + sigma;
  // ξ: Zhang takes the valley of the distance histogram; we take the median (§Rejection).
  std::vector<double> kept;
  kept.reserve(static_cast<size_t>(s.n));
  for (double v : d) {
    if (v < d_max_prev) kept.push_back(v);
  }
  auto mid = kept.begin() + static_cast<std::ptrdiff_t>(kept.size() / 2);
  std::nth_element(kept.begin(), mid, kept.end());
  return *mid;
}

// The inliers' sums about a reference point r (Register's `accumulate`).
struct FitSums {
  int64_t count = 0;
  double cost = 0.0;  // Σ residual² (the objective)
  Eigen::Vector3d sum_x = Eigen::Vector3d::Zero(), sum_q = Eigen::Vector3d::Zero();
  double sum_xx = 0.0, sum_qq = 0.0;
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  FitSums& operator+=(const FitSums& o) {
    count += o.count;
    cost += o.cost;
    sum_x += o.sum_x;
    sum_q += o.sum_q;
    sum_xx += o.sum_xx;
    sum_qq += o.sum_qq;
    H += o.H;
    g += o.g;
    C += o.C;
    return *this;
  }
};

struct FitStep {
  Pose3 dT = Pose3::Identity();
  double cost_after = 0.0;  // Σ residual² after the step
};

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// The fit from the sums about r, moved to the inliers' centroid c: for the point-to-plane fit
// J_c = [(x − c) × n ; n] = M J_r with M = [[I, −[c − r]×], [0, I]], so H_c = M H_r Mᵀ and
// g_c = M g_r, and the cost after the step d is Gauss–Newton's model Σr² + 2 dᵀg + dᵀHd; for the
// point-to-point fit Σ(x − c_x)(q − c_q)ᵀ = C − N (c_x − r)(c_q − r)ᵀ and the cost after the
// rotation R is exact, Σ|x − c_x|² + Σ|q − c_q|² − 2 tr(R Σ(x − c_x)(q − c_q)ᵀ).
FitStep SolveFit(const FitSums& s, const Eigen::Vector3d& r, bool plane_fit, double remap) {
  const double count = static_cast<double>(s.count);
  const Eigen::Vector3d ox = s.sum_x / count;  // c_x − r
  FitStep out;
  if (plane_fit) {
    Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Identity();
    M.topRightCorner<3, 3>() = -Skew(ox);
    PointToPlaneSystem sys;
    sys.H = M * s.H * M.transpose();
    sys.g = M * s.g;
    sys.centroid = r + ox;
    sys.spread_m2 = std::max(0.0, s.sum_xx - count * ox.squaredNorm());
    sys.count = s.count;
    Eigen::Matrix<double, 6, 1> d;
    out.dT = SolvePointToPlane(sys, remap, &d);
    out.cost_after = std::max(0.0, s.cost + 2.0 * d.dot(sys.g) + d.dot(sys.H * d));
    return out;
  }
  const Eigen::Vector3d oq = s.sum_q / count;
  const Eigen::Matrix3d Hxq = s.C - count * ox * oq.transpose();
  out.dT = FitRigidFromMoments(r + ox, r + oq, Hxq);
  const double sxx = s.sum_xx - count * ox.squaredNorm();
  const double sqq = s.sum_qq - count * oq.squaredNorm();
  out.cost_after = std::max(0.0, sxx + sqq - 2.0 * (out.dT.linear() * Hxq).trace());
  return out;
}

// Whether b is within the stall thresholds of a.
bool Within(const Pose3& a, const Pose3& b, const IcpConfig& config) {
  const Pose3 d = a.inverse() * b;
  return Eigen::AngleAxisd(d.linear()).angle() < config.min_update_rotation_rad &&
         d.translation().norm() < config.min_update_translation_m;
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
  auto tree = FeatureTree::Build(cloud, config.weights(), config.threads);
  if (!tree.ok()) return tree.error();
  // The features bring it (ComputeFeatures found the neighbours); otherwise a 3-D tree finds it.
  const double spacing =
      cloud.median_spacing_m > 0.0 ? cloud.median_spacing_m : MedianSpacing(cloud, *tree);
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
  const int threads = config.threads;
  Pose3 T = T_target_source_init;
  double d_max = config.initial_max_distance_m;
  std::vector<Neighbor> nn(n);
  std::vector<double> dist(n);
  std::vector<Eigen::Vector3d> x(n);

  // Closest points, each search bounded by the current D_max and started from the previous
  // iteration's match (FeatureTree::Nearest with a hint). Exact for everything that follows:
  // Zhang's statistics use only distances below D_max and the gates never grow it, so a match
  // beyond D_max is only ever an outlier (its distance is then +infinity). Zhang's sums over the
  // distances below the bound are taken in the same pass.
  auto match = [&](const Pose3& pose, double bound_m) {
    const Eigen::Matrix3d R = pose.linear();
    const double bound2 = bound_m * bound_m;
    return BlockReduce<ZhangStats>(n, threads, [&](ZhangStats& z, size_t i) {
      x[i] = pose * source.points[i];
      const Eigen::Vector3d nrm =
          has_src_normals ? Eigen::Vector3d(R * source.normals[i]) : Eigen::Vector3d::Zero();
      nn[i] =
          target.tree().Nearest(x[i], nrm, seven ? source.curvature[i] : 0.0, nn[i].index, bound2);
      const double d = std::sqrt(nn[i].distance2);
      dist[i] = d;
      if (d < bound_m) z.Add(d);
    });
  };
  // The inlier pairs (dist <= threshold) enter every sum below through these.
  auto q_of = [&](size_t i) -> const Eigen::Vector3d& {
    return tc.points[static_cast<size_t>(nn[i].index)];
  };
  auto n_of = [&](size_t i) -> const Eigen::Vector3d& {
    return tc.normals[static_cast<size_t>(nn[i].index)];
  };
  // The objective's residual of pair i with the source point at p.
  auto cost = [&](size_t i, const Eigen::Vector3d& p) {
    if (plane_fit) {
      const double r = n_of(i).dot(p - q_of(i));
      return r * r;
    }
    return (p - q_of(i)).squaredNorm();
  };
  // The inliers' sums in one pass, about a reference point r near them (the source centroid at
  // the current pose): the count, the cost, Σ(x − r), Σ|x − r|² and, for the point-to-plane fit,
  // its normal equations about r (J = [(x − r) × n ; n]), for the point-to-point fit Σ(q − r),
  // Σ|q − r|² and Σ(x − r)(q − r)ᵀ. Moved to the centroid afterwards (FitStep).
  auto accumulate = [&](double threshold, const Eigen::Vector3d& r) {
    return BlockReduce<FitSums>(n, threads, [&](FitSums& f, size_t i) {
      if (!(dist[i] <= threshold)) return;
      const Eigen::Vector3d dx = x[i] - r;
      const Eigen::Vector3d& q = q_of(i);
      ++f.count;
      f.sum_x += dx;
      f.sum_xx += dx.squaredNorm();
      if (plane_fit) {
        const Eigen::Vector3d& nq = n_of(i);
        const double res_i = nq.dot(x[i] - q);
        Eigen::Matrix<double, 6, 1> J;
        J.head<3>() = dx.cross(nq);
        J.tail<3>() = nq;
        f.H.noalias() += J * J.transpose();
        f.g.noalias() += J * res_i;
        f.cost += res_i * res_i;
      } else {
        const Eigen::Vector3d dq = q - r;
        f.sum_q += dq;
        f.sum_qq += dq.squaredNorm();
        f.C.noalias() += dx * dq.transpose();
        f.cost += (x[i] - q).squaredNorm();
      }
    });
  };
  // The source's centroid: the reference point of the sums is it at the current pose.
  const Eigen::Vector3d source_centroid =
      BlockReduce<VectorSum>(n, threads,
                             [&](VectorSum& v, size_t i) { v.value += source.points[i]; })
          .value /
      static_cast<double>(n);

  res.termination = IcpTermination::kIterationCap;
  std::array<Pose3, 4> recent;
  recent.fill(T);
  Pose3 T_matched = T;  // the pose of the last matching
  // Two phases when a fixed gate is set: the fixed gate until stalled, then Zhang's adaptive
  // rejection from D_max = the gate (docs/registration.md §Rejection).
  bool fixed_phase = config.fixed_max_distance_m > 0.0;
  if (fixed_phase) d_max = config.fixed_max_distance_m;
  for (int32_t it = 0; it < config.max_iterations; ++it) {
    const ZhangStats zhang = match(T, d_max);
    T_matched = T;
    // Non-increasing: as the registration improves the distances shrink; letting D_max grow back
    // makes Zhang's three regimes cycle around μ ≈ D (docs/registration.md §Rejection).
    d_max = fixed_phase ? config.fixed_max_distance_m
                        : std::min(d_max, ZhangThreshold(zhang, dist, d_max, res.resolution_m));
    const FitSums sums = accumulate(d_max, T * source_centroid);
    res.iterations = it + 1;
    if (sums.count < config.min_matches) {
      res.termination = IcpTermination::kTooFewMatches;
      break;
    }
    const double mse = sums.cost / static_cast<double>(sums.count);
    res.mse_history_m2.push_back(mse);
    if (mse < config.mse_threshold_m2) {
      res.termination = IcpTermination::kMseBelowThreshold;
      break;
    }
    const FitStep step =
        SolveFit(sums, T * source_centroid, plane_fit, config.remap_min_eigenvalue);
    T = step.dT * T;
    res.pose_history.push_back(T);
    res.step_cost_change.push_back(mse > 0.0 ? (sums.cost - step.cost_after) / sums.cost : 0.0);
    // Stalled: the update vanished, or the pose returned to one of the last few (a limit cycle
    // of the discrete matching, which no further iteration resolves).
    bool stalled = false;
    for (const Pose3& past : recent) stalled = stalled || Within(past, T, config);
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
  // The final statistics and the health report at the solution T. When the last step moved the
  // pose by less than the stall thresholds (or no step was taken), the last matching's pairs are
  // kept and their residuals re-evaluated at T; otherwise T is matched afresh.
  const Pose3 moved = T * T_matched.inverse();
  if (!Within(T_matched, T, config)) {
    (void)match(T, d_max);
  } else {
    ParallelFor(n, threads, [&](size_t i) { x[i] = moved * x[i]; });
  }
  std::vector<Eigen::Vector3d> xi, ni;
  xi.reserve(n);
  ni.reserve(n);
  double s3 = 0.0, sp = 0.0, sc = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!(dist[i] <= d_max)) continue;
    const Eigen::Vector3d e = x[i] - q_of(i);
    xi.push_back(x[i]);
    s3 += e.squaredNorm();
    sc += cost(i, x[i]);
    if (have_target_normals) {
      ni.push_back(n_of(i));
      const double r = n_of(i).dot(e);
      sp += r * r;
    }
  }
  res.T_target_source = T;
  res.matches = static_cast<int64_t>(n);
  res.inliers = static_cast<int64_t>(xi.size());
  res.inlier_ratio = n > 0 ? static_cast<double>(xi.size()) / static_cast<double>(n) : 0.0;
  res.max_distance_m = d_max;
  if (!xi.empty()) {
    const double count = static_cast<double>(xi.size());
    res.mse_m2 = sc / count;
    res.rms_m = std::sqrt(s3 / count);
    res.rms_plane_m = std::sqrt(sp / count);
  }
  if (have_target_normals) res.health = ComputeHealth(xi, ni, config.health);
  res.converged = res.termination == IcpTermination::kMseBelowThreshold ||
                  res.termination == IcpTermination::kStalled;
  res.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace terramesh::registration
