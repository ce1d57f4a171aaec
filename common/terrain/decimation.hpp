// Vertex decimation of a terrain mesh (seed §2.3, after Schroeder et al. 1992; docs/terrain.md
// §Decimation). The paper's simplified scheme: a vertex whose distance to the average plane of
// its triangles is small is removed by "sliding" its triangles to its closest neighbour (a
// half-edge collapse); triangles squeezed flat vanish; each pass tests one vertex out of two,
// alternating. Added here, what the paper says it lacks:
//   - feature edges (dihedral angle > feature_angle_rad) and mesh boundaries are kept: a vertex
//     on exactly two such edges may only slide along them, when it lies within the bound of the
//     line through its two neighbours on them; corners (one, or three and more) stay;
//   - no flipped triangles (a slid triangle's normal stays within max_normal_change_rad of both
//     its current normal and the normal of the input face it descends from),
//     no non-manifold edges (the link condition), no vertex where the mesh is non-manifold;
//   - an error bound: every vertex of the input mesh stays within max_error_m of the decimated
//     surface (each removed vertex is attached to a face within the bound and re-checked each
//     time that face changes);
//   - the flattest vertices go first: the plane-distance threshold rises over the passes
//     (max_error_m / 8, / 4, / 2, then max_error_m).
// The output's vertices are a subset of the input's (no repositioning); face_source follows.
#pragma once

#include <cstdint>
#include <string_view>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/core/triangle_mesh.hpp"

namespace terramesh::terrain {

// kSchroeder: the paper's vertex decimation (Decimate); kQuadric: quadric edge collapse
// (DecimateQuadric, quadric_decimation.hpp).
enum class DecimationMethod { kSchroeder, kQuadric };
std::string_view DecimationMethodName(DecimationMethod method);  // "schroeder" / "quadric"
// InvalidArgument naming the value when it is neither name.
Result<DecimationMethod> ParseDecimationMethod(std::string_view name);

struct DecimationConfig {
  double max_error_m = 0.02;
  double feature_angle_rad = DegToRad(60.0);
  double max_normal_change_rad = DegToRad(45.0);
  int32_t max_passes = 40;
  int64_t target_faces = 0;  // stop once at most this many faces remain (0: the bound only)
  bool preserve_features = true;
  // Quadric method only: weight of the boundary constraint planes (x |edge|^2, against face
  // areas).
  double boundary_weight = 10.0;

  Status Validate() const;  // names the bad field
};

struct DecimationResult {
  int64_t input_vertices = 0;
  int64_t input_faces = 0;
  int64_t output_vertices = 0;
  int64_t output_faces = 0;
  int32_t passes = 0;
  int64_t removed_vertices = 0;
  // Candidates that passed the plane criterion but were kept, by the first reason found.
  int64_t rejected_topology = 0;  // link condition
  int64_t rejected_flip = 0;      // a slid triangle would flip or degenerate
  int64_t rejected_error = 0;     // an input vertex would leave the error bound
  // Largest distance of an input vertex to the face it is attached to (<= max_error_m): an
  // upper bound of the input-vertex-to-output-surface distance.
  double max_vertex_error_m = 0.0;
};

// Decimates in place. The mesh must be edge-manifold with consistently oriented faces;
// non-manifold vertices are left untouched.
Result<DecimationResult> Decimate(TriangleMesh& mesh, const DecimationConfig& config);

// Decimate or DecimateQuadric.
Result<DecimationResult> Decimate(TriangleMesh& mesh, const DecimationConfig& config,
                                  DecimationMethod method);

}  // namespace terramesh::terrain
