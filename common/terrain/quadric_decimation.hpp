// Quadric-error edge collapse (Garland & Heckbert 1997) beside the paper's vertex decimation
// (docs/terrain.md §Decimation, "Quadric edge collapse"). Same DecimationConfig and guarantees
// as Decimate(); the differences:
//   - cost of collapsing edge vw: the area-normalised quadric error Q(p) / A of the merged
//     vertex, Q = Σ area · (n·x + d)² over the input faces it stands for (GH97 §4) plus
//     boundary constraint planes (perpendicular to the face through each boundary edge, weight
//     boundary_weight · |e|², GH97 §6); p is the minimiser (3x3 solve), or the best of v, w and
//     their midpoint when the system is ill-conditioned or its solution leaves the edge's
//     neighbourhood;
//   - vertices move (p need not be an input vertex), except: a vertex on a boundary edge stays
//     when it absorbs an interior one, and with preserve_features a vertex on a feature edge of
//     the input (dihedral angle > feature_angle_rad) never moves or goes (it only absorbs free
//     neighbours), so feature edges stay edges of the output;
//   - collapses run in passes (meshoptimizer's scheme): each pass takes every vertex's cheapest
//     edge, sorts them by cost, and collapses in that order those whose two rings were not
//     touched earlier in the pass; a collapse is refused by the link condition, an interior edge
//     joining two boundary vertices, a flipped or degenerate face (as Decimate), or an input
//     vertex leaving max_error_m of the new faces (boundary input vertices: of the new boundary
//     edges, so boundaries do not erode beyond the bound);
//   - target_faces stops the run at a budget; without one it runs until no edge passes.
// face_source follows the faces (a collapse keeps the surviving faces and their sources).
#pragma once

#include "common/terrain/decimation.hpp"

namespace terramesh::terrain {

// Decimates in place (DecimationConfig::boundary_weight applies). The mesh must have
// consistently oriented faces; vertices on non-manifold edges, or where two boundary fans meet,
// are left untouched.
Result<DecimationResult> DecimateQuadric(TriangleMesh& mesh, const DecimationConfig& config);

}  // namespace terramesh::terrain
