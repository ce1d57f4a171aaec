#include "common/estimation/trajectory_eval.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/core/pose.hpp"

namespace terramesh::estimation {
namespace {

double YawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

AteStats Ate(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
             int dims) {
  AteStats s;
  s.alignment = UmeyamaAlign(est, ref, dims);
  std::vector<double> e;
  e.reserve(est.size());
  double sum2 = 0.0;
  for (size_t i = 0; i < est.size(); ++i) {
    Eigen::Vector3d d = s.alignment.R * est[i] + s.alignment.t - ref[i];
    if (dims == 2) d.z() = 0.0;
    e.push_back(d.norm());
    sum2 += d.squaredNorm();
    s.mean_m += d.norm();
    s.max_m = std::max(s.max_m, d.norm());
  }
  const double n = static_cast<double>(est.size());
  s.rmse_m = std::sqrt(sum2 / n);
  s.mean_m /= n;
  std::sort(e.begin(), e.end());
  s.median_m = e.size() % 2 == 1 ? e[e.size() / 2] : 0.5 * (e[e.size() / 2 - 1] + e[e.size() / 2]);
  return s;
}

}  // namespace

RigidAlignment UmeyamaAlign(const std::vector<Eigen::Vector3d>& src,
                            const std::vector<Eigen::Vector3d>& dst, int dims) {
  TM_CHECK(src.size() == dst.size() && src.size() >= 2) << src.size() << " " << dst.size();
  TM_CHECK(dims == 2 || dims == 3) << dims;
  RigidAlignment a;
  const auto n = static_cast<Eigen::Index>(src.size());
  if (dims == 2) {
    // Umeyama's solution in the plane in closed form: with centred points s_i, d_i the rotation
    // angle maximising Σ d_i · R s_i is atan2(Σ s_i × d_i, Σ s_i · d_i) (no reflection can win
    // for a rotation-only fit), t = d̄ − R s̄.
    Eigen::Vector2d ms = Eigen::Vector2d::Zero(), md = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < src.size(); ++i) {
      ms += src[i].head<2>();
      md += dst[i].head<2>();
    }
    ms /= static_cast<double>(n);
    md /= static_cast<double>(n);
    double cross = 0.0, dot = 0.0;
    for (size_t i = 0; i < src.size(); ++i) {
      const Eigen::Vector2d u = src[i].head<2>() - ms, w = dst[i].head<2>() - md;
      cross += u.x() * w.y() - u.y() * w.x();
      dot += u.dot(w);
    }
    a.yaw_rad = std::atan2(cross, dot);
    a.R = Eigen::AngleAxisd(a.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector2d t = md - a.R.topLeftCorner<2, 2>() * ms;
    a.t = Eigen::Vector3d(t.x(), t.y(), 0.0);
  } else {
    Eigen::Matrix3Xd S(3, n), D(3, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      S.col(i) = src[static_cast<size_t>(i)];
      D.col(i) = dst[static_cast<size_t>(i)];
    }
    const Eigen::Matrix4d T = Eigen::umeyama(S, D, false);
    a.R = T.topLeftCorner<3, 3>();
    a.t = T.topRightCorner<3, 1>();
    a.yaw_rad = std::atan2(a.R(1, 0), a.R(0, 0));
  }
  return a;
}

Result<TrajectoryEvaluation> EvaluateTrajectory(const std::vector<TrackPoint>& estimate,
                                                const std::vector<TrackPoint>& reference,
                                                const EvaluationOptions& options) {
  if (estimate.size() < 2) return InvalidArgument("the estimate has fewer than 2 points");
  if (reference.empty()) return InvalidArgument("the reference has no points");
  TrajectoryEvaluation out;
  out.reference_points = static_cast<int64_t>(reference.size());
  std::vector<Eigen::Vector3d> est, ref;
  std::vector<std::optional<Eigen::Quaterniond>> est_q, ref_q;
  std::vector<double> times;
  size_t j = 0;
  for (const TrackPoint& r : reference) {
    while (j + 1 < estimate.size() && estimate[j + 1].t_s < r.t_s) ++j;
    if (j + 1 >= estimate.size()) break;
    const TrackPoint& a = estimate[j];
    const TrackPoint& b = estimate[j + 1];
    if (r.t_s < a.t_s || r.t_s > b.t_s) continue;
    if (r.t_s - a.t_s > options.max_gap_s || b.t_s - r.t_s > options.max_gap_s) continue;
    const double u = b.t_s > a.t_s ? (r.t_s - a.t_s) / (b.t_s - a.t_s) : 0.0;
    est.push_back(a.p_m + u * (b.p_m - a.p_m));
    ref.push_back(r.p_m);
    est_q.push_back(a.q && b.q ? std::optional<Eigen::Quaterniond>(a.q->slerp(u, *b.q))
                               : std::nullopt);
    ref_q.push_back(r.q);
    times.push_back(r.t_s);
  }
  out.matched = static_cast<int64_t>(est.size());
  if (est.size() < 3) {
    return InvalidArgument("only " + std::to_string(est.size()) + " of " +
                           std::to_string(reference.size()) +
                           " reference points fall inside the estimate's time span (at least 3 "
                           "are needed; are both on the same clock?)");
  }
  out.duration_s = times.back() - times.front();
  std::vector<double> s(ref.size(), 0.0);
  for (size_t i = 1; i < ref.size(); ++i) s[i] = s[i - 1] + (ref[i] - ref[i - 1]).norm();
  out.distance_m = s.back();
  out.ate_2d = Ate(est, ref, 2);
  out.ate_3d = Ate(est, ref, 3);
  const RigidAlignment& A = out.ate_2d.alignment;
  for (size_t i = 0; i < est.size(); ++i) {
    out.reference_m.push_back(ref[i]);
    Eigen::Vector3d p = A.R * est[i] + A.t;
    p.z() = est[i].z();
    out.estimate_aligned_m.push_back(p);
  }
  for (const double d : options.rpe_distances_m) {
    RpeStats r;
    r.distance_m = d;
    double sum2 = 0.0;
    size_t k = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
      k = std::max(k, i + 1);
      while (k < ref.size() && s[k] - s[i] < d * (1.0 - 1e-9)) ++k;  // rounding of Σ
      if (k >= ref.size()) break;
      Eigen::Vector3d e = A.R * (est[k] - est[i]) - (ref[k] - ref[i]);
      e.z() = 0.0;
      ++r.pairs;
      sum2 += e.squaredNorm();
      r.mean_m += e.norm();
      r.max_m = std::max(r.max_m, e.norm());
    }
    if (r.pairs > 0) {
      r.rmse_m = std::sqrt(sum2 / static_cast<double>(r.pairs));
      r.mean_m /= static_cast<double>(r.pairs);
      r.rmse_percent = 100.0 * r.rmse_m / d;
    }
    out.rpe.push_back(r);
  }
  Eigen::Vector3d fin = out.estimate_aligned_m.back() - ref.back();
  fin.z() = 0.0;
  out.final_error_m = fin.norm();
  out.final_error_percent = out.distance_m > 0.0 ? 100.0 * out.final_error_m / out.distance_m : 0.0;

  bool attitudes = true;
  for (size_t i = 0; i < est.size(); ++i) attitudes = attitudes && est_q[i] && ref_q[i];
  double sum2 = 0.0;
  if (attitudes) {
    out.heading_reference = "attitude";
    for (size_t i = 0; i < est.size(); ++i) {
      const double e = WrapAngle(YawOf(*est_q[i]) + A.yaw_rad - YawOf(*ref_q[i]));
      sum2 += e * e;
      out.heading_max_deg = std::max(out.heading_max_deg, std::abs(RadToDeg(e)));
      ++out.heading_samples;
    }
  } else {
    out.heading_reference = "course";
    size_t i = 0;
    for (size_t k = 1; k < ref.size(); ++k) {
      if (s[k] - s[i] < options.heading_step_m) continue;
      const Eigen::Vector3d dr = ref[k] - ref[i];
      const Eigen::Vector3d de = out.estimate_aligned_m[k] - out.estimate_aligned_m[i];
      if (de.head<2>().norm() > 1e-9) {
        const double e = WrapAngle(std::atan2(de.y(), de.x()) - std::atan2(dr.y(), dr.x()));
        sum2 += e * e;
        out.heading_max_deg = std::max(out.heading_max_deg, std::abs(RadToDeg(e)));
        ++out.heading_samples;
      }
      i = k;
    }
  }
  if (out.heading_samples > 0) {
    out.heading_rmse_deg = RadToDeg(std::sqrt(sum2 / static_cast<double>(out.heading_samples)));
  }
  return out;
}

}  // namespace terramesh::estimation
