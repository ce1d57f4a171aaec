// The whole pipeline on synthetic scans: counts add up, faces face the scanner, face_source.
#include "common/terrain/pipeline.hpp"

#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/terrain/synthetic_scan.hpp"

namespace terramesh::terrain {
namespace {

TEST(Pipeline, ReportsEachStageAsItEndsAndStopsWhenTold) {
  const Scan scan = test::MakeSyntheticScan(test::MakeRockyTerrain(20, 3), {});
  std::vector<std::pair<std::string, double>> seen;
  double last_elapsed = 0.0;
  auto record = [&](std::string_view stage, double fraction, double elapsed_s) {
    EXPECT_GE(elapsed_s, last_elapsed);
    last_elapsed = elapsed_s;
    seen.emplace_back(std::string(stage), fraction);
    return true;
  };
  auto full = BuildTerrainMesh(scan, {}, record);
  ASSERT_TRUE(full.ok()) << full.error().ToString();
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0], std::make_pair(std::string("delaunay"), 1.0 / 3.0));
  EXPECT_EQ(seen[1], std::make_pair(std::string("shadow_filter"), 2.0 / 3.0));
  EXPECT_EQ(seen[2], std::make_pair(std::string("decimation"), 1.0));
  // The same mesh as without the callback.
  auto plain = BuildTerrainMesh(scan, {});
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->mesh.faces, full->mesh.faces);

  seen.clear();
  last_elapsed = 0.0;
  TerrainMeshConfig no_decimation;
  no_decimation.decimate = false;
  ASSERT_TRUE(BuildTerrainMesh(scan, no_decimation, record).ok());
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1].second, 1.0);

  // Stopped after the triangulation: an error naming the stage, no later stage runs.
  int calls = 0;
  auto stopped = BuildTerrainMesh(scan, {}, [&](std::string_view, double, double) {
    ++calls;
    return false;
  });
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(stopped.error().message.find("cancelled after delaunay"), std::string::npos)
      << stopped.error().message;
  EXPECT_EQ(calls, 1);
}

TEST(Pipeline, CountsAddUpAndFacesFaceTheScanner) {
  // Jittered beam angles: no four returns are cocircular, the Delaunay triangulation is unique.
  test::SyntheticScanConfig sc;
  sc.angle_jitter_steps = 0.1;
  const Scan scan = test::MakeSyntheticScan(test::MakeRockyTerrain(40, 2), sc);
  ASSERT_GT(scan.size(), 10000u);
  TerrainMeshConfig cfg;
  cfg.keep_full_mesh = true;
  auto r = BuildTerrainMesh(scan, cfg);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->points, static_cast<int64_t>(scan.size()));
  EXPECT_EQ(r->delaunay_triangles, r->removed_cv + r->removed_perimeter + r->removed_discontinuity +
                                       r->filtered_triangles);
  EXPECT_GT(r->removed_cv, 0);  // rocks cast shadows
  EXPECT_EQ(r->filtered_triangles, static_cast<int64_t>(r->full_mesh.faces.size()));
  EXPECT_EQ(r->decimated_triangles, static_cast<int64_t>(r->mesh.faces.size()));
  EXPECT_LT(r->decimated_triangles, r->filtered_triangles);
  EXPECT_NEAR(r->thresholds.cv_percent, 8.0, 1e-9);
  EXPECT_FALSE(r->triangulation_stats.fell_back_to_cgal);
  EXPECT_GT(r->times.total_s, 0.0);
  // Every face records its scan.
  ASSERT_EQ(r->mesh.face_source.size(), r->mesh.faces.size());
  for (int32_t s : r->mesh.face_source) EXPECT_EQ(s, scan.id);
  // Counter-clockwise seen from the scanner: the normal points back to the optical centre.
  const Eigen::Vector3d eye = scan.T_map_scanner_estimated.translation();
  int64_t away = 0;
  for (size_t f = 0; f < r->full_mesh.faces.size(); ++f) {
    away += r->full_mesh.FaceNormal(f).dot(eye - r->full_mesh.FaceCentroid(f)) <= 0.0;
  }
  EXPECT_EQ(away, 0);
  // The reference mesher gives the same counts.
  cfg.method = DelaunayMethod::kCgal;
  cfg.decimate = false;
  auto c = BuildTerrainMesh(scan, cfg);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->delaunay_triangles, r->delaunay_triangles);
  EXPECT_EQ(c->removed_cv, r->removed_cv);
  EXPECT_EQ(c->removed_perimeter, r->removed_perimeter);
  EXPECT_EQ(c->removed_discontinuity, r->removed_discontinuity);
}

TEST(Pipeline, TooFewReturnsIsAClearError) {
  Scan scan;
  scan.grid.rows = 1;
  scan.grid.cols = 2;
  scan.grid.azimuth_step_rad = scan.grid.elevation_step_rad = 0.01;
  scan.points_scanner = {{10, 0, 0}, {10, 0.1, 0}};
  scan.row = {0, 0};
  scan.col = {0, 1};
  auto r = BuildTerrainMesh(scan);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("at least 3"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace terramesh::terrain
