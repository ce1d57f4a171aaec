#include "common/terrain/shadow_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/core/check.hpp"

namespace terramesh::terrain {

std::vector<uint8_t> TrueShadowFaces(const Scan& scan, const std::vector<Face>& faces,
                                     const RangeCaster& cast, const ShadowTruthConfig& config) {
  TM_CHECK(config.subdivisions >= 1) << "subdivisions=" << config.subdivisions;
  const Pose3 T = scan.T_map_scanner_true.value_or(scan.T_map_scanner_estimated);
  const Eigen::Vector3d origin = T.translation();
  const int s = config.subdivisions;
  const auto stride = static_cast<size_t>(s + 1);
  std::vector<double> rt(stride * stride, 0.0);
  std::vector<uint8_t> out(faces.size(), 0);
  const auto& p = scan.points_scanner;
  for (size_t f = 0; f < faces.size(); ++f) {
    const Eigen::Vector3d& a = p[static_cast<size_t>(faces[f][0])];
    const Eigen::Vector3d& b = p[static_cast<size_t>(faces[f][1])];
    const Eigen::Vector3d& c = p[static_cast<size_t>(faces[f][2])];
    const double r_mean = (a.norm() + b.norm() + c.norm()) / 3.0;
    bool miss = false;
    for (int i = 0; i <= s && !miss; ++i) {
      for (int j = 0; i + j <= s; ++j) {
        const Eigen::Vector3d q = (i * a + j * b + (s - i - j) * c) / s;
        const std::optional<double> r = cast(origin, T.linear() * q.normalized());
        if (!r) {
          miss = true;
          break;
        }
        rt[static_cast<size_t>(i) * stride + static_cast<size_t>(j)] = *r;
      }
    }
    if (miss) {
      out[f] = 1;
      continue;
    }
    double jump = 0.0;
    for (int i = 0; i <= s; ++i) {
      for (int j = 0; i + j <= s; ++j) {
        const double x = rt[static_cast<size_t>(i) * stride + static_cast<size_t>(j)];
        if (i + j + 1 <= s) {
          jump = std::max(
              jump, std::abs(x - rt[static_cast<size_t>(i + 1) * stride + static_cast<size_t>(j)]));
          jump = std::max(
              jump, std::abs(x - rt[static_cast<size_t>(i) * stride + static_cast<size_t>(j + 1)]));
        }
        if (j >= 1 && i + j <= s && i + 1 <= s) {
          jump = std::max(
              jump,
              std::abs(x - rt[static_cast<size_t>(i + 1) * stride + static_cast<size_t>(j - 1)]));
        }
      }
    }
    out[f] = jump > config.relative_jump * r_mean ? 1 : 0;
  }
  return out;
}

std::vector<double> InteriorRangeDiscrepancy(const Scan& scan, const std::vector<Face>& faces,
                                             const RangeCaster& cast, int subdivisions) {
  TM_CHECK(subdivisions >= 1) << "subdivisions=" << subdivisions;
  const Pose3 T = scan.T_map_scanner_true.value_or(scan.T_map_scanner_estimated);
  const Eigen::Vector3d origin = T.translation();
  const int s = subdivisions;
  const auto& p = scan.points_scanner;
  std::vector<double> out(faces.size(), 0.0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const Eigen::Vector3d& a = p[static_cast<size_t>(faces[f][0])];
    const Eigen::Vector3d& b = p[static_cast<size_t>(faces[f][1])];
    const Eigen::Vector3d& c = p[static_cast<size_t>(faces[f][2])];
    double worst = 0.0;
    for (int i = 0; i <= s && std::isfinite(worst); ++i) {
      for (int j = 0; i + j <= s; ++j) {
        if (i == s || j == s || i + j == 0) continue;  // a vertex
        const Eigen::Vector3d q = (i * a + j * b + (s - i - j) * c) / s;
        const double r_tri = q.norm();
        const std::optional<double> r = cast(origin, T.linear() * (q / r_tri));
        if (!r) {
          worst = std::numeric_limits<double>::infinity();
          break;
        }
        worst = std::max(worst, std::abs(r_tri - *r));
      }
    }
    out[f] = worst;
  }
  return out;
}

std::vector<uint8_t> TrueShadowFacesInterior(const Scan& scan, const std::vector<Face>& faces,
                                             const RangeCaster& cast,
                                             const InteriorTruthConfig& config) {
  const std::vector<double> e = InteriorRangeDiscrepancy(scan, faces, cast, config.subdivisions);
  const auto& p = scan.points_scanner;
  std::vector<uint8_t> out(faces.size(), 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const double r0 = p[static_cast<size_t>(faces[f][0])].norm();
    const double r1 = p[static_cast<size_t>(faces[f][1])].norm();
    const double r2 = p[static_cast<size_t>(faces[f][2])].norm();
    const double spread = std::max({r0, r1, r2}) - std::min({r0, r1, r2});
    const double tol =
        config.noise_sigmas * config.range_noise_sigma_m + config.spread_fraction * spread;
    out[f] = e[f] > tol ? 1 : 0;
  }
  return out;
}

ShadowScore ScoreShadows(const std::vector<uint8_t>& truth, const std::vector<uint8_t>& removed) {
  TM_CHECK_EQ(truth.size(), removed.size());
  ShadowScore s;
  for (size_t f = 0; f < truth.size(); ++f) {
    const bool t = truth[f] != 0, r = removed[f] != 0;
    if (t && r) ++s.true_positive;
    if (!t && r) ++s.false_positive;
    if (t && !r) ++s.false_negative;
    if (!t && !r) ++s.true_negative;
  }
  const auto tp = static_cast<double>(s.true_positive);
  if (s.true_positive + s.false_positive > 0) {
    s.precision = tp / static_cast<double>(s.true_positive + s.false_positive);
  }
  if (s.true_positive + s.false_negative > 0) {
    s.recall = tp / static_cast<double>(s.true_positive + s.false_negative);
  }
  return s;
}

}  // namespace terramesh::terrain
