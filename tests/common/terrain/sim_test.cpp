// The terrain pipeline on simulated scans (docs/terrain.md): decimation measured against the full
// mesh and the true surface, and the ERC MarsYard heightmap (real third-party terrain) through the
// same pipeline.
#include <cmath>

#include <gtest/gtest.h>

#include "common/io/dem_io.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/mesh_distance.hpp"
#include "common/terrain/pipeline.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::terrain {
namespace {

const sim::World& DefaultWorld() {
  static const sim::World world = sim::GenerateWorld({}).value();
  return world;
}

Scan SimScan(const sim::World& world, double step_deg, double x, double y, double yaw) {
  sim::LidarConfig lc;
  lc.azimuth_step_rad = lc.elevation_step_rad = DegToRad(step_deg);
  const sim::LidarSimulator lidar(world, lc);
  const Pose3 base = sim::RoverPoseOnGround(world, x, y, yaw).value();
  Scan s = lidar.AcquireFromBase(base, 7).value();
  s.id = 42;
  return s;
}

// Structural guarantees of a pipeline result: counts add up, every face has its source, faces
// are counter-clockwise seen from the scanner, every full-mesh vertex within the bound.
void ExpectPipelineGuarantees(const Scan& scan, const TerrainMeshResult& r, double bound_m) {
  EXPECT_EQ(r.delaunay_triangles,
            r.removed_cv + r.removed_perimeter + r.removed_discontinuity + r.filtered_triangles);
  ASSERT_EQ(r.mesh.face_source.size(), r.mesh.faces.size());
  for (int32_t s : r.mesh.face_source) ASSERT_EQ(s, scan.id);
  const Eigen::Vector3d eye = scan.T_map_scanner_estimated.translation();
  int64_t away = 0;
  for (size_t f = 0; f < r.full_mesh.faces.size(); ++f) {
    away += r.full_mesh.FaceNormal(f).dot(eye - r.full_mesh.FaceCentroid(f)) <= 0.0;
  }
  EXPECT_EQ(away, 0);
  for (const auto& a : FaceAdjacency(r.mesh)) {
    for (int32_t x : a) ASSERT_NE(x, kNonManifold);
  }
  auto dec = SurfaceDistance::Build(r.mesh);
  ASSERT_TRUE(dec.ok());
  double worst = 0.0;
  for (const Face& f : r.full_mesh.faces) {
    for (int32_t v : f)
      worst = std::max(worst, dec->Distance(r.full_mesh.vertices[static_cast<size_t>(v)]));
  }
  EXPECT_LE(worst, bound_m + 1e-9);
  EXPECT_LE(r.decimation.max_vertex_error_m, bound_m);
}

// The shadow filters against the simulator's truths: shadow_sim_test.cpp.

// A ~50k-point rocky scan: decimation with a 2 cm bound reaches <= 25 % of the triangles, keeps
// every guarantee, and adds no more than the bound to the full mesh's error on the true surface
// within 20 m of the scanner.
TEST(TerrainSim, DecimationOnARockyScanAgainstTheTrueSurface) {
  const sim::World& world = DefaultWorld();
  const Scan scan = SimScan(world, 0.17, 20.0, 60.0, 0.0);
  ASSERT_GT(scan.size(), 45000u);
  const auto truth = SurfaceDistance::Build(world.mesh).value();
  const Eigen::Vector3d eye = scan.T_map_scanner_true->translation();
  auto near = [&](const Eigen::Vector3d& p) { return (p - eye).norm() <= 20.0; };
  for (DecimationMethod method : {DecimationMethod::kSchroeder, DecimationMethod::kQuadric}) {
    SCOPED_TRACE(std::string(DecimationMethodName(method)));
    TerrainMeshConfig cfg;
    cfg.keep_full_mesh = true;
    cfg.shadow.raster_discontinuity = true;  // so that the full mesh itself is near the truth
    cfg.decimator = method;
    cfg.decimation.max_error_m = 0.02;
    const TerrainMeshResult r = BuildTerrainMesh(scan, cfg).value();
    ExpectPipelineGuarantees(scan, r, 0.02);
    EXPECT_LE(r.decimated_triangles, r.filtered_triangles / 4);
    const SurfaceErrorStats full = SampledSurfaceError(r.full_mesh, truth, 3, near);
    const SurfaceErrorStats dec = SampledSurfaceError(r.mesh, truth, 3, near);
    const std::string name(DecimationMethodName(method));
    RecordProperty(name + "_full_truth20_max_mm", std::to_string(1e3 * full.max_m));
    RecordProperty(name + "_dec_truth20_max_mm", std::to_string(1e3 * dec.max_m));
    RecordProperty(name + "_dec_truth20_rms_mm", std::to_string(1e3 * dec.rms_m));
    EXPECT_GT(dec.samples, 10000);
    EXPECT_LE(dec.max_m, full.max_m + 0.02);
    EXPECT_LE(dec.rms_m, 0.01);
  }
}

// The ERC MarsYard heightmap (GeoTIFF via common/io, sim::WorldFromHeightmap) meshes and
// decimates with the same guarantees.
TEST(TerrainSim, ErcMarsYardHeightmapMeshesWithTheSameGuarantees) {
  TM_REQUIRE_DATA("terrain/erc_marsyard/marsyard2022_terrain_hm.tif");
  auto dem = io::ReadDem(test::DataDir() / "terrain/erc_marsyard/marsyard2022_terrain_hm.tif");
  ASSERT_TRUE(dem.ok()) << dem.error().ToString();
  double lowest = 1e300;
  for (size_t i = 0; i < dem->heights_m.size(); ++i) {
    if (dem->nodata_mask[i] == 0) lowest = std::min(lowest, dem->heights_m[i]);
  }
  std::vector<float> h(dem->heights_m.size());
  for (size_t i = 0; i < h.size(); ++i) {
    h[i] = static_cast<float>(dem->nodata_mask[i] == 0 ? dem->heights_m[i] : lowest);
  }
  auto world = sim::WorldFromHeightmap(h, dem->rows, dem->cols, dem->cell_size_x_m);
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  const double size = (dem->cols - 1) * dem->cell_size_x_m;
  const Scan scan = SimScan(*world, 0.26, 0.2 * size, 0.5 * size, 0.0);
  ASSERT_GT(scan.size(), 5000u);
  for (DecimationMethod method : {DecimationMethod::kSchroeder, DecimationMethod::kQuadric}) {
    SCOPED_TRACE(std::string(DecimationMethodName(method)));
    TerrainMeshConfig cfg;
    cfg.keep_full_mesh = true;
    cfg.shadow.raster_discontinuity = true;  // as docs/terrain.md's MarsYard counts were taken
    cfg.decimator = method;
    cfg.decimation.max_error_m = 0.02;
    const TerrainMeshResult r = BuildTerrainMesh(scan, cfg).value();
    EXPECT_FALSE(r.triangulation_stats.fell_back_to_cgal);
    ExpectPipelineGuarantees(scan, r, 0.02);
    EXPECT_LE(r.decimated_triangles, r.filtered_triangles / 2);
    const std::string name(DecimationMethodName(method));
    RecordProperty("marsyard_points", std::to_string(r.points));
    RecordProperty("marsyard_" + name + "_decimated", std::to_string(r.decimated_triangles));
  }
}

}  // namespace
}  // namespace terramesh::terrain
