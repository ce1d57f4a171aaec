// The terrain pipeline of seed §2 (docs/terrain.md): scan -> (θ, φ) Delaunay mesh -> shadow
// filtering (CV, then perimeter) -> decimation. Every face records the scan it came from
// (TriangleMesh::face_source = scan.id).
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/scan.hpp"
#include "common/core/triangle_mesh.hpp"
#include "common/terrain/decimation.hpp"
#include "common/terrain/delaunay.hpp"
#include "common/terrain/quadric_decimation.hpp"
#include "common/terrain/shadow_filter.hpp"

namespace terramesh::terrain {

struct TerrainMeshConfig {
  DelaunayMethod method = DelaunayMethod::kRasterFlip;
  ShadowFilterConfig shadow;
  bool decimate = true;
  // The decimator (docs/terrain.md §Decimation). The paper's vertex decimation by default: at the
  // same bound the quadric edge collapse leaves fewer triangles with smaller errors but takes
  // 3-4x as long (docs/bench/terrain.md), and the pipeline's time is its target.
  DecimationMethod decimator = DecimationMethod::kSchroeder;
  DecimationConfig decimation;
  // Vertices in the map frame (through the scan's T_map_scanner_estimated) or the scanner frame.
  bool map_frame = true;
  // Keep the full-resolution filtered mesh and the removed faces (pictures, error figures).
  bool keep_full_mesh = false;
};

struct StageTimes {
  double delaunay_s = 0.0;
  double shadow_filter_s = 0.0;  // the filter fused with the mesh export
  double decimation_s = 0.0;
  double total_s = 0.0;
};

struct TerrainMeshResult {
  TriangleMesh mesh;  // the final mesh (decimated when config.decimate)
  // When keep_full_mesh: the filtered mesh before decimation, with one vertex per scan point
  // (index = point index), and the faces each filter removed, on the same vertices.
  TriangleMesh full_mesh;
  std::vector<Face> removed_cv_faces;
  std::vector<Face> removed_perimeter_faces;
  std::vector<Face> removed_discontinuity_faces;  // the raster test (config.shadow)

  int64_t points = 0;
  int64_t delaunay_triangles = 0;
  int64_t removed_cv = 0;
  int64_t removed_perimeter = 0;
  int64_t removed_discontinuity = 0;  // by the raster test after CV and perimeter
  int64_t filtered_triangles = 0;     // after the shadow filters
  int64_t decimated_triangles = 0;    // == mesh.faces.size() when decimating
  ShadowThresholds thresholds;
  Triangulation2 triangulation_stats;  // counts only (faces cleared)
  DecimationResult decimation;
  StageTimes times;
};

// InvalidArgument for an invalid scan, fewer than 3 returns, or a bad config (naming it).
Result<TerrainMeshResult> BuildTerrainMesh(const Scan& scan, const TerrainMeshConfig& config = {});

// Called as each stage ends ("delaunay", "shadow_filter", "decimation"), with the fraction of the
// stages done and the seconds since the start; returning false stops the pipeline there
// (FailedPrecondition "meshing cancelled after STAGE").
using MeshStageCallback =
    std::function<bool(std::string_view stage, double fraction, double elapsed_s)>;
Result<TerrainMeshResult> BuildTerrainMesh(const Scan& scan, const TerrainMeshConfig& config,
                                           const MeshStageCallback& on_stage);

}  // namespace terramesh::terrain
