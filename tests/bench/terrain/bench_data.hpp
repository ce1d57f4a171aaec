// Shared inputs of the terrain benchmarks: simulated scans of the default world (docs/sim.md)
// from one rover pose, built once per process. ~50k returns at 0.17° steps; ~1M at 0.04°.
#pragma once

#include <map>

#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/mesh_distance.hpp"
#include "common/terrain/pipeline.hpp"

namespace terramesh::terrain::bench {

inline const sim::World& DefaultWorld() {
  static const sim::World world = sim::GenerateWorld({}).value();
  return world;
}

inline const SurfaceDistance& WorldDistance() {
  static const SurfaceDistance d = SurfaceDistance::Build(DefaultWorld().mesh).value();
  return d;
}

// The rover at (20, 60) looking east, the mast scanner pitched down 15° (sim default).
inline const Scan& SimScan(double step_deg) {
  static std::map<double, Scan> cache;
  auto it = cache.find(step_deg);
  if (it != cache.end()) return it->second;
  sim::LidarConfig lc;
  lc.azimuth_step_rad = lc.elevation_step_rad = DegToRad(step_deg);
  const sim::LidarSimulator lidar(DefaultWorld(), lc);
  const Pose3 base = sim::RoverPoseOnGround(DefaultWorld(), 20.0, 60.0, 0.0).value();
  return cache.emplace(step_deg, lidar.AcquireFromBase(base, 1).value()).first->second;
}
inline const Scan& Scan50k() { return SimScan(0.17); }
inline const Scan& Scan1M() { return SimScan(0.04); }

// The shadow-filtered full-resolution mesh of the 50k scan (map frame), the decimation input:
// the paper's filters and the raster test (99,688 triangles; docs/terrain.md's decimation
// figures were measured on it).
inline const TriangleMesh& FullMesh50k() {
  static const TriangleMesh mesh = [] {
    TerrainMeshConfig cfg;
    cfg.decimate = false;
    cfg.shadow.raster_discontinuity = true;
    return BuildTerrainMesh(Scan50k(), cfg).value().mesh;
  }();
  return mesh;
}
inline const SurfaceDistance& FullMeshDistance50k() {
  static const SurfaceDistance d = SurfaceDistance::Build(FullMesh50k()).value();
  return d;
}

// The decimation budget of the comparisons: 24 % of the input triangles (the paper's
// 97,623 -> 23,775).
inline int64_t Budget50k() {
  return static_cast<int64_t>(0.24 * static_cast<double>(FullMesh50k().faces.size()));
}

// Quality of a decimated mesh: RMS / max distance to the full mesh (samples on the decimated
// surface), max distance of the full mesh's vertices to it, and max distance to the true world
// surface within 20 m of the scanner; recorded as benchmark counters in millimetres.
struct Quality {
  double rms_to_full_mm, max_to_full_mm, max_full_to_dec_mm, rms_truth20_mm, max_truth20_mm;
};
inline Quality MeasureQuality(const TriangleMesh& dec) {
  Quality q{};
  const SurfaceErrorStats a = SampledSurfaceError(dec, FullMeshDistance50k(), 3);
  q.rms_to_full_mm = 1e3 * a.rms_m;
  q.max_to_full_mm = 1e3 * a.max_m;
  const SurfaceDistance d = SurfaceDistance::Build(dec).value();
  double worst = 0.0;
  for (const auto& v : FullMesh50k().vertices) worst = std::max(worst, d.Distance(v));
  q.max_full_to_dec_mm = 1e3 * worst;
  const Eigen::Vector3d eye = Scan50k().T_map_scanner_true->translation();
  const SurfaceErrorStats t = SampledSurfaceError(
      dec, WorldDistance(), 3, [&](const Eigen::Vector3d& p) { return (p - eye).norm() <= 20.0; });
  q.rms_truth20_mm = 1e3 * t.rms_m;
  q.max_truth20_mm = 1e3 * t.max_m;
  return q;
}

}  // namespace terramesh::terrain::bench
