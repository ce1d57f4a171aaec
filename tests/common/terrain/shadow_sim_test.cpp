// Shadow filters against the simulator's truths (docs/terrain.md §Shadow filtering): precision
// and recall of the paper's filters (CV + perimeter, the default) and of those + the raster
// discontinuity test on rocky scans from several poses and worlds at both of the paper's steps,
// and on the ERC MarsYard heightmap; and the 5 cm target for the decimated mesh on the
// true surface within 20 m of the scanner, which the shadows the paper's CV leaves near the
// scanner used to break.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "common/io/dem_io.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/mesh_distance.hpp"
#include "common/terrain/pipeline.hpp"
#include "common/terrain/shadow_truth.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::terrain {
namespace {

struct SimPose {
  uint64_t world_seed;
  double x_m, y_m, yaw_rad;
};
// Two generated worlds, five rover poses looking over rocks, craters and (seed 1) the cliff.
const SimPose kPoses[] = {
    {1, 20, 60, 0.0}, {1, 30, 40, 0.6}, {1, 15, 90, -0.5}, {2, 20, 60, 0.0}, {2, 40, 30, 1.0}};

const sim::World& WorldOf(uint64_t seed) {
  static const sim::World w1 = sim::GenerateWorld({}).value();
  static const sim::World w2 = [] {
    sim::WorldConfig c;
    c.seed = 2;
    return sim::GenerateWorld(c).value();
  }();
  return seed == 1 ? w1 : w2;
}

Scan SimScan(const sim::World& world, double step_deg, const SimPose& p) {
  sim::LidarConfig lc;
  lc.azimuth_step_rad = lc.elevation_step_rad = DegToRad(step_deg);
  const sim::LidarSimulator lidar(world, lc);
  const Pose3 base = sim::RoverPoseOnGround(world, p.x_m, p.y_m, p.yaw_rad).value();
  Scan s = lidar.AcquireFromBase(base, 7).value();
  s.id = 42;
  return s;
}

struct Tally {
  int64_t tp = 0, fp = 0, fn = 0;
  void Add(const ShadowScore& s) {
    tp += s.true_positive;
    fp += s.false_positive;
    fn += s.false_negative;
  }
  double Precision() const { return tp + fp > 0 ? double(tp) / double(tp + fp) : 1.0; }
  double Recall() const { return tp + fn > 0 ? double(tp) / double(tp + fn) : 1.0; }
};

// Scores of the paper's filters and of those + the raster test against the jump truth (10 %) and
// the interior truth, summed over the given scans.
struct Scores {
  Tally paper_jump, paper_interior, ours_jump, ours_interior;
};

void ScoreScan(const Scan& scan, const RangeCaster& cast, Scores& out) {
  const Triangulation2 tri = TriangulateScan(scan).value();
  std::vector<double> range(scan.size());
  double rmax = 0.0;
  for (size_t i = 0; i < scan.size(); ++i) {
    range[i] = scan.points_scanner[i].norm();
    rmax = std::max(rmax, range[i]);
  }
  const ShadowFilterConfig cfg;
  const ShadowThresholds t = ResolveShadowThresholds(cfg, scan.grid, rmax).value();
  const auto paper = ClassifyShadows(scan.points_scanner, range, tri.faces, t);
  const auto disc = RasterDiscontinuities(range, scan.row, scan.col, scan.grid, cfg.raster);
  const auto ours =
      ClassifyShadows(scan.points_scanner, range, scan.row, scan.col, disc, tri.faces, t);
  const auto jump = TrueShadowFaces(scan, tri.faces, cast);
  const auto interior = TrueShadowFacesInterior(scan, tri.faces, cast);
  out.paper_jump.Add(ScoreShadows(jump, paper));
  out.paper_interior.Add(ScoreShadows(interior, paper));
  out.ours_jump.Add(ScoreShadows(jump, ours));
  out.ours_interior.Add(ScoreShadows(interior, ours));
}

RangeCaster CasterFor(const sim::RayCaster& caster) {
  return [&caster](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    auto hit = caster.Cast(o, d, 0.3, 2000.0);
    return hit ? std::optional<double>(hit->distance_m) : std::nullopt;
  };
}

void Report(const std::string& name, const Scores& s) {
  auto one = [&](const std::string& what, const Tally& t) {
    ::testing::Test::RecordProperty(name + "_" + what + "_precision",
                                    std::to_string(t.Precision()));
    ::testing::Test::RecordProperty(name + "_" + what + "_recall", std::to_string(t.Recall()));
    std::printf("%s %-15s P %.3f R %.3f (TP %lld FP %lld FN %lld)\n", name.c_str(), what.c_str(),
                t.Precision(), t.Recall(), static_cast<long long>(t.tp),
                static_cast<long long>(t.fp), static_cast<long long>(t.fn));
  };
  one("paper_jump", s.paper_jump);
  one("paper_interior", s.paper_interior);
  one("ours_jump", s.ours_jump);
  one("ours_interior", s.ours_interior);
}

// The target (recall >= 0.97 and precision >= 0.90 for both steps) is NOT met by either
// filter under either truth (docs/terrain.md §Shadow filtering has the figures); these floors pin
// the measured values so that regressions are caught. What the raster test buys is recall: under
// the interior truth +0.54 (0.26°) and +0.33 (0.16°), at a precision 0.38 and 0.33 lower; under
// the jump truth recall >= 0.97 at both steps, at a precision far below 0.90.
TEST(ShadowSim, PrecisionAndRecallOverPosesAndWorlds) {
  struct Floors {
    double step_deg;
    double paper_jump_p, paper_jump_r, paper_interior_p, paper_interior_r, ours_interior_p,
        ours_interior_r, ours_jump_r;
  };
  // Measured (docs/terrain.md): 0.26°: paper 0.859 / 0.857 (jump), 0.968 / 0.360 (interior);
  // ours 0.242 / 0.995 (jump), 0.589 / 0.901 (interior). 0.16°: paper 0.469 / 0.961,
  // 0.931 / 0.595; ours 0.204 / 0.998, 0.606 / 0.926.
  for (const Floors& f : {Floors{0.26, 0.85, 0.85, 0.96, 0.35, 0.58, 0.89, 0.99},
                          Floors{0.16, 0.46, 0.95, 0.92, 0.58, 0.60, 0.92, 0.99}}) {
    Scores s;
    for (const SimPose& p : kPoses) {
      const sim::World& world = WorldOf(p.world_seed);
      const sim::RayCaster caster = sim::RayCaster::Build(world.mesh).value();
      ScoreScan(SimScan(world, f.step_deg, p), CasterFor(caster), s);
    }
    Report("step_" + std::to_string(f.step_deg).substr(0, 4), s);
    EXPECT_GT(s.ours_interior.tp, 5000);
    EXPECT_GE(s.paper_jump.Precision(), f.paper_jump_p);
    EXPECT_GE(s.paper_jump.Recall(), f.paper_jump_r);
    EXPECT_GE(s.paper_interior.Precision(), f.paper_interior_p);
    EXPECT_GE(s.paper_interior.Recall(), f.paper_interior_r);
    EXPECT_GE(s.ours_interior.Precision(), f.ours_interior_p);
    EXPECT_GE(s.ours_interior.Recall(), f.ours_interior_r);
    EXPECT_GE(s.ours_jump.Recall(), f.ours_jump_r);
    EXPECT_GT(s.ours_interior.Recall(), s.paper_interior.Recall() + 0.2);
    // Every true shadow of the jump truth the paper's filters find, ours find too (the raster
    // test only adds removals), so its recall there cannot drop.
    EXPECT_GE(s.ours_jump.Recall(), s.paper_jump.Recall());
  }
}

// The decimation target on the ~50k-point rocky scan (0.17°, the reproduction's scan):
// <= 25 % of the input triangles with maximum error <= 5 cm on the true surface within 20 m of
// the scanner, with the raster test added to the shadow filters (raster_discontinuity); the
// paper's filters alone (the default) leave shadow triangles there 0.127 m off the surface. The
// same target holds on the four other poses
// (measured 24-34 mm; the paper's filters alone 119-187 mm).
TEST(ShadowSim, DecimatedMeshWithin5cmOfTheTrueSurfaceNearTheScanner) {
  for (const SimPose& p : kPoses) {
    const sim::World& world = WorldOf(p.world_seed);
    const Scan scan = SimScan(world, 0.17, p);
    ASSERT_GT(scan.size(), 45000u);
    const auto truth = SurfaceDistance::Build(world.mesh).value();
    const Eigen::Vector3d eye = scan.T_map_scanner_true->translation();
    auto near = [&](const Eigen::Vector3d& q) { return (q - eye).norm() <= 20.0; };
    double max_m[2] = {0.0, 0.0};
    // The paper's filters alone only on the reproduction's pose (the test's time).
    const bool reference = p.world_seed == 1 && p.x_m == 20.0;
    for (bool raster : {false, true}) {
      if (!raster && !reference) continue;
      TerrainMeshConfig cfg;
      cfg.decimation.max_error_m = 0.02;
      cfg.shadow.raster_discontinuity = raster;
      const TerrainMeshResult r = BuildTerrainMesh(scan, cfg).value();
      const SurfaceErrorStats e = SampledSurfaceError(r.mesh, truth, 3, near);
      max_m[raster] = e.max_m;
      const std::string name =
          "pose_" + std::to_string(p.world_seed) + "_" + std::to_string(static_cast<int>(p.x_m)) +
          "_" + std::to_string(static_cast<int>(p.y_m)) + (raster ? "_raster" : "_paper");
      RecordProperty(name + "_truth20_max_mm", std::to_string(1e3 * e.max_m));
      RecordProperty(name + "_decimated_percent",
                     std::to_string(100.0 * static_cast<double>(r.decimated_triangles) /
                                    static_cast<double>(r.filtered_triangles)));
      std::printf(
          "%s: %lld -> %lld triangles (%.1f %%), removed CV %lld perimeter %lld raster "
          "%lld; true surface within 20 m: max %.1f mm, RMS %.2f mm\n",
          name.c_str(), static_cast<long long>(r.filtered_triangles),
          static_cast<long long>(r.decimated_triangles),
          100.0 * static_cast<double>(r.decimated_triangles) /
              static_cast<double>(r.filtered_triangles),
          static_cast<long long>(r.removed_cv), static_cast<long long>(r.removed_perimeter),
          static_cast<long long>(r.removed_discontinuity), 1e3 * e.max_m, 1e3 * e.rms_m);
      EXPECT_GT(e.samples, 10000);
      if (raster) {
        EXPECT_LE(4 * r.decimated_triangles, r.filtered_triangles) << name;
        EXPECT_LE(e.max_m, 0.05) << name;
      }
    }
    if (reference) {
      EXPECT_GT(max_m[0], 0.1);  // the paper's filters: 127 mm
      EXPECT_LT(max_m[1], max_m[0]);
    }
  }
}

// The ERC MarsYard heightmap (real third-party terrain): scored like the generated worlds.
TEST(ShadowSim, ErcMarsYardScores) {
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
  const sim::RayCaster caster = sim::RayCaster::Build(world->mesh).value();
  for (double step : {0.26, 0.16}) {
    Scores s;
    ScoreScan(SimScan(*world, step, {0, 0.2 * size, 0.5 * size, 0.0}), CasterFor(caster), s);
    Report("marsyard_step_" + std::to_string(step).substr(0, 4), s);
    EXPECT_GT(s.ours_interior.tp + s.ours_interior.fn, 0);
    EXPECT_GE(s.ours_interior.Recall(), s.paper_interior.Recall());
  }
}

}  // namespace
}  // namespace terramesh::terrain
