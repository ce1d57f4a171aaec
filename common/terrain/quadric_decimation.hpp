// Quadric-error edge collapse (Garland & Heckbert 1997) beside the paper's vertex decimation
// (docs/terrain.md §Decimation, "Quadric edge collapse"). Same DecimationConfig and guarantees
// as Decimate(); the differences:
//   - cost of collapsing edge vw: the quadric error Q(p) of the merged vertex, Q = Σ area ·
//     (n·x + d)² over the input faces it stands for (GH97 Eq. (2), area-weighted, §5), plus
//     boundary constraint planes (perpendicular to the face through each boundary edge, weight
//     boundary_weight · |e|², GH97 §6) and, with preserve_features, the same through each
//     feature edge of the input (dihedral angle > feature_angle_rad); plus a small edge-length
//     term 1e-3 · A · |vw|²; an edge whose mean squared plane distance Q(p) / A exceeds
//     max_error_m² is no candidate. p is the minimiser (3x3 solve), or the minimum on the
//     segment vw when the system is ill-conditioned or its solution leaves the edge's
//     neighbourhood;
//   - vertices move (p need not be an input vertex), except that a boundary vertex stays where
//     it is when it absorbs an interior one, and two boundary vertices joined by an interior
//     edge never merge;
//   - collapses run in passes (meshoptimizer's scheme): each pass takes every vertex's cheapest
//     edge, sorts them by cost, and collapses in that order those whose two rings were not
//     touched earlier in the pass; a collapse is refused by the link condition, an interior edge
//     joining two boundary vertices, a flipped or degenerate face (as Decimate), or an input
//     vertex leaving max_error_m of the new faces (boundary input vertices: of the new boundary
//     edges, so boundaries do not erode beyond the bound);
//   - the other direction (output surface to input) is estimated per face as Decimate does;
//   - target_faces stops the run at a budget; without one it runs until a pass collapses
//     nothing (at most 4 · max_passes passes).
// face_source follows the faces (a collapse keeps the surviving faces and their sources).
#pragma once

#include "common/terrain/decimation.hpp"

namespace terramesh::terrain {

// Decimates in place (DecimationConfig::boundary_weight applies). The mesh must have
// consistently oriented faces; vertices on non-manifold edges, or where two boundary fans meet,
// are left untouched.
Result<DecimationResult> DecimateQuadric(TriangleMesh& mesh, const DecimationConfig& config);

}  // namespace terramesh::terrain
