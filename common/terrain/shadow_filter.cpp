#include "common/terrain/shadow_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/core/check.hpp"
#include "common/core/pose.hpp"

namespace terramesh::terrain {

double DefaultCvThresholdPercent(double step_rad) {
  // Through (0.16°, 4 %) and (0.26°, 8 %): 40 % per degree.
  const double step_deg = RadToDeg(step_rad);
  return std::clamp(4.0 + 40.0 * (step_deg - 0.16), kMinCvPercent, kMaxCvPercent);
}

Status RasterShadowConfig::Validate() const {
  auto bad = [](const char* field, double v) {
    return InvalidArgument(std::string("shadow filter: raster.") + field + " must be >= 0, got " +
                           std::to_string(v));
  };
  if (!(range_noise_sigma_m >= 0.0) || !std::isfinite(range_noise_sigma_m))
    return bad("range_noise_sigma_m", range_noise_sigma_m);
  if (!(noise_sigmas >= 0.0) || !std::isfinite(noise_sigmas))
    return bad("noise_sigmas", noise_sigmas);
  if (!(relative_step_change >= 0.0) || !std::isfinite(relative_step_change))
    return bad("relative_step_change", relative_step_change);
  return Status::Ok();
}

Result<ShadowThresholds> ResolveShadowThresholds(const ShadowFilterConfig& config,
                                                 const ScanGrid& grid, double max_range_m) {
  if (config.raster_discontinuity) TM_RETURN_IF_ERROR(config.raster.Validate());
  ShadowThresholds t;
  const double step = std::max(std::abs(grid.azimuth_step_rad), std::abs(grid.elevation_step_rad));
  if (config.cv_threshold_percent) {
    t.cv_percent = *config.cv_threshold_percent;
    if (!(t.cv_percent > 0.0) || !std::isfinite(t.cv_percent)) {
      return InvalidArgument("shadow filter: cv_threshold_percent must be > 0, got " +
                             std::to_string(t.cv_percent));
    }
  } else {
    if (!(step > 0.0) || !std::isfinite(step)) {
      return InvalidArgument("shadow filter: the scan's angular step is " + std::to_string(step) +
                             " rad; set cv_threshold_percent explicitly");
    }
    t.cv_percent = DefaultCvThresholdPercent(step);
  }
  if (config.max_perimeter_m) {
    t.max_perimeter_m = *config.max_perimeter_m;
    if (!(t.max_perimeter_m > 0.0) || std::isnan(t.max_perimeter_m)) {
      return InvalidArgument("shadow filter: max_perimeter_m must be > 0, got " +
                             std::to_string(t.max_perimeter_m));
    }
  } else {
    t.max_perimeter_m = max_range_m > 0.0 ? kPerimeterRangeFraction * max_range_m : 1e300;
  }
  return t;
}

double RangeCvPercent(double r0, double r1, double r2) {
  const double m = (r0 + r1 + r2) / 3.0;
  const double var = ((r0 - m) * (r0 - m) + (r1 - m) * (r1 - m) + (r2 - m) * (r2 - m)) / 2.0;
  return 100.0 * std::sqrt(var) / std::abs(m);
}

namespace {

// The paper's two tests on one face: 0 kept, 1 CV, 2 perimeter. CV > t  <=>  s² > (t/100)² m²,
// s² = Σ(ri - m)² / 2 (no square root, no division).
inline int PaperTest(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& r,
                     const Face& f, double t2, double pmax) {
  const auto a = static_cast<size_t>(f[0]), b = static_cast<size_t>(f[1]),
             d = static_cast<size_t>(f[2]);
  const double r0 = r[a], r1 = r[b], r2 = r[d];
  const double m = (r0 + r1 + r2) * (1.0 / 3.0);
  const double ss = 0.5 * ((r0 - m) * (r0 - m) + (r1 - m) * (r1 - m) + (r2 - m) * (r2 - m));
  if (ss > t2 * m * m) return 1;
  const double per = (p[a] - p[b]).norm() + (p[b] - p[d]).norm() + (p[d] - p[a]).norm();
  return per > pmax ? 2 : 0;
}

inline double SquaredCvFraction(const ShadowThresholds& t) {
  return t.cv_percent * t.cv_percent / (100.0 * 100.0);
}

// Whether the step d1 = c - b of a raster edge is not explained by a continuous surface, given
// the ranges a0, a before and d, d3 after it on the same raster line (NaN when absent). A
// neighbouring step witnesses continuity only when it is itself continued by the step beyond it
// (or nothing lies beyond it): a step next to a larger jump is not "continued" by that jump.
bool Discontinuous(double a0, double a, double b, double c, double d, double d3, double tau,
                   double rho) {
  const bool has_a = !std::isnan(a), has_d = !std::isnan(d);
  if (!has_a && !has_d) return false;  // no raster context (a corner): left to CV
  auto continues = [&](double step, double witness) {
    return std::abs(step - witness) <= tau + rho * std::abs(witness);
  };
  const double d1 = c - b, d0 = b - a, d2 = d - c;
  // A witness is sound when the step beyond continues it (or nothing lies beyond it), or when
  // it and d1 continue each other and the step beyond is the larger (a jump past a smooth pair).
  auto sound = [&](double w, double beyond) {
    return std::isnan(beyond) || continues(w, beyond) ||
           (continues(w, d1) && continues(d1, w) && std::abs(beyond) > std::abs(w));
  };
  const bool left = has_a && sound(d0, a - a0);
  const bool right = has_d && sound(d2, d3 - d);
  if (left && continues(d1, d0)) return false;
  if (right && continues(d1, d2)) return false;
  if (left && right && d1 >= std::min(d0, d2) && d1 <= std::max(d0, d2)) return false;  // a kink
  // Between two unsound neighbours, a step smaller than both is the inside of a feature one or
  // two cells wide.
  if (has_a && has_d && !left && !right && std::abs(d1) < std::min(std::abs(d0), std::abs(d2))) {
    return false;
  }
  return true;
}

}  // namespace

ShadowFilterCounts FilterShadows(const std::vector<Eigen::Vector3d>& p,
                                 const std::vector<double>& r, const std::vector<Face>& faces,
                                 const ShadowThresholds& thresholds, std::vector<Face>& kept,
                                 std::vector<Face>* removed_cv,
                                 std::vector<Face>* removed_perimeter) {
  ShadowFilterCounts c;
  c.input_faces = static_cast<int64_t>(faces.size());
  const double t2 = SquaredCvFraction(thresholds);
  const double pmax = thresholds.max_perimeter_m;
  kept.reserve(kept.size() + faces.size());
  for (const Face& f : faces) {
    const Face out = {f[0], f[2], f[1]};
    switch (PaperTest(p, r, f, t2, pmax)) {
      case 1:
        ++c.removed_cv;
        if (removed_cv != nullptr) removed_cv->push_back(out);
        break;
      case 2:
        ++c.removed_perimeter;
        if (removed_perimeter != nullptr) removed_perimeter->push_back(out);
        break;
      default:
        kept.push_back(out);
    }
  }
  c.kept = static_cast<int64_t>(kept.size());
  return c;
}

std::vector<uint8_t> RasterDiscontinuities(const std::vector<double>& r,
                                           const std::vector<int32_t>& row,
                                           const std::vector<int32_t>& col, const ScanGrid& grid,
                                           const RasterShadowConfig& config) {
  TM_CHECK_EQ(r.size(), row.size());
  TM_CHECK_EQ(r.size(), col.size());
  // The ranges on the raster with a border of kPad NaN cells, so that the lines through every
  // edge read without bounds checks.
  constexpr int64_t kPad = 3;
  const int64_t stride = int64_t{grid.cols} + 2 * kPad;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> raster(static_cast<size_t>(stride * (int64_t{grid.rows} + 2 * kPad)), nan);
  auto cell = [&](size_t i) {
    return static_cast<size_t>((row[i] + kPad) * stride + col[i] + kPad);
  };
  for (size_t i = 0; i < r.size(); ++i) raster[cell(i)] = r[i];
  const double tau = config.noise_sigmas * config.range_noise_sigma_m * std::sqrt(6.0);
  const double rho = config.relative_step_change;
  // Forward neighbours k = 0 (row, col + 1), 1 (row + 1, col), 2 (row + 1, col + 1),
  // 3 (row + 1, col - 1).
  const int64_t off[4] = {1, stride, stride + 1, stride - 1};
  std::vector<uint8_t> out(r.size(), 0);
  const double* base = raster.data();
  for (size_t i = 0; i < r.size(); ++i) {
    const double* q = base + cell(i);
    unsigned bits = 0;
    for (int k = 0; k < 4; ++k) {
      const int64_t o = off[k];
      const double c = q[o];
      if (std::isnan(c)) continue;
      if (Discontinuous(q[-2 * o], q[-o], q[0], c, q[2 * o], q[3 * o], tau, rho)) bits |= 1u << k;
    }
    out[i] = static_cast<uint8_t>(bits);
  }
  return out;
}

bool FaceCrossesDiscontinuity(const std::vector<uint8_t>& disc, const std::vector<int32_t>& row,
                              const std::vector<int32_t>& col, const Face& face) {
  for (int e = 0; e < 3; ++e) {
    auto u = static_cast<size_t>(face[static_cast<size_t>(e)]);
    auto v = static_cast<size_t>(face[static_cast<size_t>((e + 1) % 3)]);
    int32_t dy = row[v] - row[u], dx = col[v] - col[u];
    if (dy < 0 || (dy == 0 && dx < 0)) {
      std::swap(u, v);
      dy = -dy;
      dx = -dx;
    }
    if (dy > 1 || dx > 1 || dx < -1) return true;  // skips a cell with no return
    const int k = dy == 0 ? 0 : (dx == 0 ? 1 : (dx == 1 ? 2 : 3));
    if ((disc[u] >> k) & 1u) return true;
  }
  return false;
}

ShadowFilterCounts FilterShadows(const std::vector<Eigen::Vector3d>& p,
                                 const std::vector<double>& r, const std::vector<int32_t>& row,
                                 const std::vector<int32_t>& col, const std::vector<uint8_t>& disc,
                                 const std::vector<Face>& faces, const ShadowThresholds& thresholds,
                                 std::vector<Face>& kept, std::vector<Face>* removed_cv,
                                 std::vector<Face>* removed_perimeter,
                                 std::vector<Face>* removed_discontinuity) {
  TM_CHECK_EQ(disc.size(), r.size());
  ShadowFilterCounts c;
  c.input_faces = static_cast<int64_t>(faces.size());
  const double t2 = SquaredCvFraction(thresholds);
  const double pmax = thresholds.max_perimeter_m;
  kept.reserve(kept.size() + faces.size());
  for (const Face& f : faces) {
    const Face out = {f[0], f[2], f[1]};
    switch (PaperTest(p, r, f, t2, pmax)) {
      case 1:
        ++c.removed_cv;
        if (removed_cv != nullptr) removed_cv->push_back(out);
        break;
      case 2:
        ++c.removed_perimeter;
        if (removed_perimeter != nullptr) removed_perimeter->push_back(out);
        break;
      default:
        if (FaceCrossesDiscontinuity(disc, row, col, f)) {
          ++c.removed_discontinuity;
          if (removed_discontinuity != nullptr) removed_discontinuity->push_back(out);
        } else {
          kept.push_back(out);
        }
    }
  }
  c.kept = static_cast<int64_t>(kept.size());
  return c;
}

std::vector<uint8_t> ClassifyShadows(const std::vector<Eigen::Vector3d>& p,
                                     const std::vector<double>& r, const std::vector<Face>& faces,
                                     const ShadowThresholds& thresholds) {
  std::vector<uint8_t> out(faces.size(), 0);
  const double t2 = SquaredCvFraction(thresholds);
  for (size_t f = 0; f < faces.size(); ++f) {
    out[f] = static_cast<uint8_t>(PaperTest(p, r, faces[f], t2, thresholds.max_perimeter_m));
  }
  return out;
}

std::vector<uint8_t> ClassifyShadows(const std::vector<Eigen::Vector3d>& p,
                                     const std::vector<double>& r, const std::vector<int32_t>& row,
                                     const std::vector<int32_t>& col,
                                     const std::vector<uint8_t>& disc,
                                     const std::vector<Face>& faces,
                                     const ShadowThresholds& thresholds) {
  std::vector<uint8_t> out = ClassifyShadows(p, r, faces, thresholds);
  for (size_t f = 0; f < faces.size(); ++f) {
    if (out[f] == 0 && FaceCrossesDiscontinuity(disc, row, col, faces[f])) out[f] = 3;
  }
  return out;
}

}  // namespace terramesh::terrain
