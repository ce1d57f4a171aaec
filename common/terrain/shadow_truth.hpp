// Ground truth for the shadow filter (docs/terrain.md §Shadow ground truth). A triangle of the
// (θ, φ) mesh is a true shadow when its interior does not lie on the world's surface as the
// scanner sees it. Rays from the scanner through a barycentric grid of points of the triangle
// (subdivisions per edge) are cast into the true surface; two readings:
//   interior truth (TrueShadowFacesInterior, the definition taken literally): a ray
//     misses, or the triangle's own range along a ray differs from the true range by more than
//     the tolerance a correctly meshed continuous surface meets;
//   jump truth (TrueShadowFaces): a ray misses, or the true range jumps between neighbouring
//     rays by more than relative_jump x the triangle's mean range.
// The caster is the simulator's (common/sim RayCaster), passed in so that this module does not
// depend on common/sim.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/core/scan.hpp"
#include "common/core/triangle_mesh.hpp"

namespace terramesh::terrain {

// Range to the first hit along a unit ray in the map frame, nullopt for a miss.
using RangeCaster =
    std::function<std::optional<double>(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir)>;

struct ShadowTruthConfig {
  int subdivisions = 8;
  double relative_jump = 0.10;
};

// faces index scan.points_scanner; the scan's T_map_scanner_true (else _estimated) places them.
std::vector<uint8_t> TrueShadowFaces(const Scan& scan, const std::vector<Face>& faces,
                                     const RangeCaster& cast, const ShadowTruthConfig& config = {});

// The literal reading of "its interior does not lie on the world's surface" (docs/terrain.md
// §Shadow ground truth): for sample points q of the triangle (a barycentric grid, subdivisions
// per edge, the three vertices excluded), the triangle's own range along the scanner ray through
// q, |q|, against the true range along that ray. Per face, the largest |r_tri - r_true| over the
// samples, +infinity when a ray misses the world.
std::vector<double> InteriorRangeDiscrepancy(const Scan& scan, const std::vector<Face>& faces,
                                             const RangeCaster& cast, int subdivisions = 8);

// A face is a true shadow when a sample ray misses the world or its discrepancy exceeds the
// tolerance a correctly meshed continuous surface meets (docs/terrain.md §Shadow ground truth):
//   noise_sigmas x range_noise_sigma_m   the vertices' range noise, which the triangle
//                                        interpolates (5 sigma: the largest of ~3e5 vertices);
// + spread_fraction x (max - min vertex range)   a step of gap g crossed by the triangle leaves
//                                        its interior >= g (1/2 - 1/subdivisions) off the surface;
//                                        a plane, however oblique, leaves it on the surface.
struct InteriorTruthConfig {
  int subdivisions = 8;
  double range_noise_sigma_m = 0.005;
  double noise_sigmas = 5.0;
  double spread_fraction = 0.25;
};
std::vector<uint8_t> TrueShadowFacesInterior(const Scan& scan, const std::vector<Face>& faces,
                                             const RangeCaster& cast,
                                             const InteriorTruthConfig& config = {});

struct ShadowScore {
  int64_t true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
  double precision = 1.0, recall = 1.0;
};
// removed[f] != 0 where the filter removed face f.
ShadowScore ScoreShadows(const std::vector<uint8_t>& truth, const std::vector<uint8_t>& removed);

}  // namespace terramesh::terrain
