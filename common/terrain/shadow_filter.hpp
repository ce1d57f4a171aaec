// Shadow filtering (seed §2.2, docs/terrain.md §Shadow filtering). A triangle of the (θ, φ)
// Delaunay mesh that spans a range discontinuity (an object in front of another) models no
// surface. The paper's two filters, in order:
//   1. coefficient of variation of the three vertex ranges, CV = s / |r_mean| x 100 (seed Eq. 2,
//      s the sample standard deviation, n - 1 = 2), removed when CV > cv_threshold_percent;
//   2. perimeter: the remaining triangles whose 3D perimeter exceeds max_perimeter_m (the long
//      triangles the convex hull spans at the scan's extremities);
// and, beyond the paper (what it says CV lacks: CV measures the grazing angle and cannot tell a
// small gap near the scanner from an oblique surface), a third test on the scan's raster:
//   3. range discontinuity: a face with an edge across which the range step is not continued by
//      the raster's steps on either side, or an edge that skips a raster cell (no return there).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/core/scan.hpp"
#include "common/core/triangle_mesh.hpp"

namespace terramesh::terrain {

// The paper's 8 % at 0.26° and 4 % at 0.16° steps, linear in the step through these two points
// and clamped to [kMinCvPercent, kMaxCvPercent] (docs/terrain.md §Shadow filtering).
inline constexpr double kMinCvPercent = 1.0;
inline constexpr double kMaxCvPercent = 20.0;
double DefaultCvThresholdPercent(double step_rad);

// Default perimeter threshold: kPerimeterRangeFraction x the largest return range of the scan
// (docs/terrain.md §Shadow filtering gives the measurements behind it).
inline constexpr double kPerimeterRangeFraction = 0.25;

// The raster discontinuity test (docs/terrain.md §Shadow filtering, "Raster discontinuity").
// Along the line of raster cells u--, u-, u, v, v+, v++ through a raster edge (u, v) — row,
// column or diagonal neighbours — the range steps are d0 = r(u) - r(u-), d1 = r(v) - r(u),
// d2 = r(v+) - r(v) (and d-1, d3 beyond). A step x is continued by a witness step w when
// |x - w| <= tau + rho |w|. The edge is continuous when d1 is continued by d0 or d2, or lies
// between them (a kink, min(d0, d2) <= d1 <= max(d0, d2)), using only witnesses that are
// sound: continued by the step beyond them (d0 by d-1, d2 by d3; absent counts as sound), or
// continuing d1 both ways with a larger step beyond (a smooth pair next to a jump) — so a jump
// does not vouch for its neighbour; or, between two unsound neighbours, when |d1| is smaller
// than both (the inside of a feature one or two cells wide);
// else it is a discontinuity. A plane seen at grazing angle α has d1 / d0 - 1 ≈ 2 d0 / r
// ≈ 2 step / tan α, under rho = 0.5 down to α ≈ 4 steps (1° at 0.26°); tau = noise_sigmas x
// range_noise_sigma_m x sqrt(6) is the noise of a second difference. With neither neighbour
// present (a raster corner) the edge is left to CV.
struct RasterShadowConfig {
  double range_noise_sigma_m = 0.005;  // the ILRIS-3D's 5 mm (seed §2)
  double noise_sigmas = 4.0;
  double relative_step_change = 0.5;  // rho
  Status Validate() const;            // names the bad field
};

struct ShadowFilterConfig {
  std::optional<double> cv_threshold_percent;  // unset: DefaultCvThresholdPercent(scan step)
  std::optional<double> max_perimeter_m;       // unset: kPerimeterRangeFraction x max range
  // The raster discontinuity test after the paper's two filters (opt-in; false: the paper's
  // filters only). Off by default: at rho = 0.5 it also removes grazing ground, which cuts a
  // single scan's mesh apart 10-16 m out (docs/terrain.md §Shadow filtering).
  bool raster_discontinuity = false;
  RasterShadowConfig raster;
};

struct ShadowThresholds {
  double cv_percent = 8.0;
  double max_perimeter_m = 1e300;
};
// The scan's step is the larger of its azimuth and elevation steps. InvalidArgument for a
// non-positive or non-finite threshold.
Result<ShadowThresholds> ResolveShadowThresholds(const ShadowFilterConfig& config,
                                                 const ScanGrid& grid, double max_range_m);

struct ShadowFilterCounts {
  int64_t input_faces = 0;
  int64_t removed_cv = 0;
  int64_t removed_perimeter = 0;
  int64_t removed_discontinuity = 0;  // by the raster test, of the faces both filters kept
  int64_t kept = 0;
};

// The paper's filters fused into the mesh export: faces are counter-clockwise in (θ, φ); kept
// faces are appended to `kept` reversed (counter-clockwise seen from the scanner, TriangleMesh's
// convention); removed faces go to the optional lists in the same orientation.
// points_scanner and range_m are per vertex (range_m[i] = |points_scanner[i]|).
ShadowFilterCounts FilterShadows(const std::vector<Eigen::Vector3d>& points_scanner,
                                 const std::vector<double>& range_m, const std::vector<Face>& faces,
                                 const ShadowThresholds& thresholds, std::vector<Face>& kept,
                                 std::vector<Face>* removed_cv = nullptr,
                                 std::vector<Face>* removed_perimeter = nullptr);

// Per point of a scan, bit k set when the raster edge from the point to its forward neighbour k
// is a discontinuity: k = 0 (row, col + 1), 1 (row + 1, col), 2 (row + 1, col + 1),
// 3 (row + 1, col - 1). range_m, row and col are per point; TM_CHECKs equal sizes.
std::vector<uint8_t> RasterDiscontinuities(const std::vector<double>& range_m,
                                           const std::vector<int32_t>& row,
                                           const std::vector<int32_t>& col, const ScanGrid& grid,
                                           const RasterShadowConfig& config);
// Whether a face has a discontinuity edge or an edge that skips a raster cell.
bool FaceCrossesDiscontinuity(const std::vector<uint8_t>& discontinuities,
                              const std::vector<int32_t>& row, const std::vector<int32_t>& col,
                              const Face& face);

// All three filters fused into the export (CV, perimeter, then the raster test on what both kept),
// for a scan's faces: `discontinuities` from RasterDiscontinuities on the same points.
ShadowFilterCounts FilterShadows(const std::vector<Eigen::Vector3d>& points_scanner,
                                 const std::vector<double>& range_m,
                                 const std::vector<int32_t>& row, const std::vector<int32_t>& col,
                                 const std::vector<uint8_t>& discontinuities,
                                 const std::vector<Face>& faces, const ShadowThresholds& thresholds,
                                 std::vector<Face>& kept, std::vector<Face>* removed_cv = nullptr,
                                 std::vector<Face>* removed_perimeter = nullptr,
                                 std::vector<Face>* removed_discontinuity = nullptr);

// Per face: 0 kept, 1 removed by CV, 2 removed by perimeter (the paper's filters, as
// FilterShadows); with `discontinuities`, 3 removed by the raster test.
std::vector<uint8_t> ClassifyShadows(const std::vector<Eigen::Vector3d>& points_scanner,
                                     const std::vector<double>& range_m,
                                     const std::vector<Face>& faces,
                                     const ShadowThresholds& thresholds);
std::vector<uint8_t> ClassifyShadows(const std::vector<Eigen::Vector3d>& points_scanner,
                                     const std::vector<double>& range_m,
                                     const std::vector<int32_t>& row,
                                     const std::vector<int32_t>& col,
                                     const std::vector<uint8_t>& discontinuities,
                                     const std::vector<Face>& faces,
                                     const ShadowThresholds& thresholds);

// CV of one triangle's vertex ranges (seed Eq. 2), in percent.
double RangeCvPercent(double r0, double r1, double r2);

}  // namespace terramesh::terrain
