#include "common/terrain/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <string>

namespace terramesh::terrain {
namespace {
double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Result<TerrainMeshResult> BuildTerrainMesh(const Scan& scan, const TerrainMeshConfig& config) {
  return BuildTerrainMesh(scan, config, nullptr);
}

Result<TerrainMeshResult> BuildTerrainMesh(const Scan& scan, const TerrainMeshConfig& config,
                                           const MeshStageCallback& on_stage) {
  const auto t_start = std::chrono::steady_clock::now();
  const double stages = config.decimate ? 3.0 : 2.0;
  double done = 0.0;
  auto stage_ended = [&](std::string_view stage) -> Status {
    done += 1.0;
    if (on_stage && !on_stage(stage, done / stages, Since(t_start))) {
      return FailedPrecondition("meshing cancelled after " + std::string(stage));
    }
    return Status::Ok();
  };
  if (config.decimate) TM_RETURN_IF_ERROR(config.decimation.Validate());
  TerrainMeshResult out;
  out.points = static_cast<int64_t>(scan.size());

  auto t0 = std::chrono::steady_clock::now();
  Result<Triangulation2> tri = TriangulateScan(scan, config.method);
  if (!tri.ok()) return tri.error();
  out.times.delaunay_s = Since(t0);
  out.delaunay_triangles = static_cast<int64_t>(tri->faces.size());
  TM_RETURN_IF_ERROR(stage_ended("delaunay"));

  // Shadow filter fused with the export into the mesh.
  t0 = std::chrono::steady_clock::now();
  const size_t n = scan.size();
  std::vector<double> range(n);
  double max_range = 0.0;
  for (size_t i = 0; i < n; ++i) {
    range[i] = scan.points_scanner[i].norm();
    max_range = std::max(max_range, range[i]);
  }
  Result<ShadowThresholds> thr = ResolveShadowThresholds(config.shadow, scan.grid, max_range);
  if (!thr.ok()) return thr.error();
  out.thresholds = *thr;
  TriangleMesh mesh;
  ShadowFilterCounts counts;
  if (config.shadow.raster_discontinuity) {
    const std::vector<uint8_t> disc =
        RasterDiscontinuities(range, scan.row, scan.col, scan.grid, config.shadow.raster);
    counts = FilterShadows(scan.points_scanner, range, scan.row, scan.col, disc, tri->faces,
                           out.thresholds, mesh.faces,
                           config.keep_full_mesh ? &out.removed_cv_faces : nullptr,
                           config.keep_full_mesh ? &out.removed_perimeter_faces : nullptr,
                           config.keep_full_mesh ? &out.removed_discontinuity_faces : nullptr);
  } else {
    counts = FilterShadows(scan.points_scanner, range, tri->faces, out.thresholds, mesh.faces,
                           config.keep_full_mesh ? &out.removed_cv_faces : nullptr,
                           config.keep_full_mesh ? &out.removed_perimeter_faces : nullptr);
  }
  mesh.vertices.resize(n);
  if (config.map_frame) {
    const Pose3& T = scan.T_map_scanner_estimated;
    for (size_t i = 0; i < n; ++i) mesh.vertices[i] = T * scan.points_scanner[i];
  } else {
    std::copy(scan.points_scanner.begin(), scan.points_scanner.end(), mesh.vertices.begin());
  }
  mesh.face_source.assign(mesh.faces.size(), static_cast<int32_t>(scan.id));
  out.times.shadow_filter_s = Since(t0);
  out.removed_cv = counts.removed_cv;
  out.removed_perimeter = counts.removed_perimeter;
  out.removed_discontinuity = counts.removed_discontinuity;
  out.filtered_triangles = counts.kept;
  out.triangulation_stats = std::move(*tri);
  out.triangulation_stats.faces.clear();
  out.triangulation_stats.faces.shrink_to_fit();
  TM_RETURN_IF_ERROR(stage_ended("shadow_filter"));

  if (config.keep_full_mesh) out.full_mesh = mesh;
  if (config.decimate) {
    t0 = std::chrono::steady_clock::now();
    Result<DecimationResult> d = Decimate(mesh, config.decimation, config.decimator);
    if (!d.ok()) return d.error();
    out.decimation = *d;
    out.times.decimation_s = Since(t0);
    TM_RETURN_IF_ERROR(stage_ended("decimation"));
  } else {
    RemoveUnreferencedVertices(mesh);
  }
  out.decimated_triangles = static_cast<int64_t>(mesh.faces.size());
  out.mesh = std::move(mesh);
  out.times.total_s = Since(t_start);
  return out;
}

}  // namespace terramesh::terrain
