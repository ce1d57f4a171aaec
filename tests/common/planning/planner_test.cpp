// The planner end to end: clear errors for bad starts and goals, and plans on a simulated world
// that keep the rover's footprint off the rocks the world generator placed (ground truth).
#include "common/planning/planner.hpp"

#include <cmath>
#include <limits>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/core/pose.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/pipeline.hpp"
#include "tests/common/planning/test_meshes.hpp"

namespace terramesh::planning {
namespace {

using ::testing::HasSubstr;

CostProfile Profile(const std::string& spec) {
  auto p = ParseCostProfile(spec);
  EXPECT_TRUE(p.ok()) << p.error().ToString();
  return *p;
}

// The first x = x0, x0 + 0.3, ... (up to `steps` tries) where (x, y) lies on a passable face:
// moves a start or goal off rocks and crater walls onto passable ground.
double PassableXNear(Planner& planner, const CostProfile& profile, double x0, double y, int steps) {
  double x = x0;
  for (int k = 0; k < steps; ++k, x += 0.3) {
    auto loc = planner.locator().Locate(x, y);
    if (loc.ok() && planner.Model(profile).Passable(loc->face)) return x;
  }
  ADD_FAILURE() << "no passable ground near (" << x0 << ", " << y << ")";
  return x;
}

TEST(Planner, ErrorsNameWhatIsWrong) {
  // Flat ground with a 60-degree wall across x in [10, 11] m.
  auto planner = Planner::Create(test::GridMesh(
      31, 11, 1.0, [](double x, double) { return x >= 10.5 && x < 11.5 ? 3.0 : 0.0; }));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance");
  PlanRequest req;
  req.start_x_m = 2.0, req.start_y_m = 5.0, req.goal_x_m = 50.0, req.goal_y_m = 5.0;
  auto off = planner->Plan(profile, req);
  ASSERT_FALSE(off.ok());
  EXPECT_EQ(off.error().code, ErrorCode::kOutOfRange);
  EXPECT_THAT(off.error().message, HasSubstr("goal: (50, 5) is off the mesh"));

  req.goal_x_m = 11.0;
  auto wall = planner->Plan(profile, req);
  ASSERT_FALSE(wall.ok());
  EXPECT_EQ(wall.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(wall.error().message, HasSubstr("goal (11, 5) is on impassable face"));
  EXPECT_THAT(wall.error().message, HasSubstr("> max_slope 25 deg"));

  req.goal_x_m = 20.0;
  auto cut = planner->Plan(profile, req);
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().code, ErrorCode::kNotFound);
  EXPECT_THAT(cut.error().message, HasSubstr("unreachable"));
  EXPECT_THAT(cut.error().message, HasSubstr("the closest it got is face"));

  req.goal_x_m = 8.0;
  req.start_x_m = std::nan("");
  auto nan = planner->Plan(profile, req);
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(nan.error().message, HasSubstr("start"));
}

TEST(Planner, AStartOnAnImpassableFaceMayMoveToTheNearestPassableOneWithinTheRadius) {
  // The 60-degree wall of the test above: its faces span x in [10, 12] m; the nearest passable
  // face centres to (11, 5) are 1/3 m beyond the wall's foot, 4/3 m away in x.
  auto planner = Planner::Create(test::GridMesh(
      31, 11, 1.0, [](double x, double) { return x >= 10.5 && x < 11.5 ? 3.0 : 0.0; }));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance");
  PlanRequest req;
  req.start_x_m = 11.0, req.start_y_m = 5.0, req.goal_x_m = 5.0, req.goal_y_m = 5.0;
  auto strict = planner->Plan(profile, req);
  ASSERT_FALSE(strict.ok());
  EXPECT_THAT(strict.error().message, HasSubstr("start (11, 5) is on impassable face"));
  req.start_escape_radius_m = 1.2;  // no passable centre that close
  auto near = planner->Plan(profile, req);
  ASSERT_FALSE(near.ok());
  EXPECT_THAT(near.error().message, HasSubstr("is on impassable face"));

  req.start_escape_radius_m = 2.0;
  auto moved = planner->Plan(profile, req);
  ASSERT_TRUE(moved.ok()) << moved.error().ToString();
  const TerrainGraph& g = planner->graph();
  CostModel& model = planner->Model(profile);
  EXPECT_TRUE(model.Passable(moved->start.face));
  EXPECT_TRUE(model.Passable(moved->faces.front()));
  // The nearest passable centre by brute force over every face.
  double best = std::numeric_limits<double>::infinity();
  for (int32_t f = 0; f < g.face_count(); ++f) {
    if (model.Passable(f)) {
      best = std::min(best, (g.Centroid(f).head<2>() - Eigen::Vector2d(11.0, 5.0)).norm());
    }
  }
  EXPECT_NEAR(moved->start_escape_m, best, 1e-9);
  EXPECT_GT(moved->start_escape_m, 1.2);
  EXPECT_LE(moved->start_escape_m, 2.0);
  EXPECT_NEAR((moved->waypoints.front().point.head<2>() - Eigen::Vector2d(11.0, 5.0)).norm(),
              moved->start_escape_m, 1e-9);
  // Every face under the plan after its first waypoint is passable.
  for (int32_t f : moved->faces) EXPECT_TRUE(model.Passable(f)) << f;

  // A passable start is never moved.
  req.start_x_m = 8.0;
  auto stays = planner->Plan(profile, req);
  ASSERT_TRUE(stays.ok());
  EXPECT_EQ(stays->start_escape_m, 0.0);
  EXPECT_NEAR(stays->waypoints.front().point.x(), 8.0, 1e-9);
}

// A passable sliver shut in by impassable ground: eight flat faces around (4, 4), inside a ring
// of vertices raised 1 m (the faces touching it slope ~78 deg). Strict, the goal is unreachable;
// with the escape radius the plan begins at the nearest passable face outside the ring.
TEST(Planner, AStartShutInByImpassableGroundMayMoveOutWithinTheRadius) {
  auto planner = Planner::Create(test::GridMesh(41, 41, 0.2, [](double x, double y) {
    const double d = std::max(std::abs(x - 4.0), std::abs(y - 4.0));
    return std::abs(d - 0.4) < 1e-6 ? 1.0 : 0.0;
  }));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance:footprint_radius_m=0");
  CostModel& model = planner->Model(profile);
  const TerrainGraph& g = planner->graph();
  PlanRequest req;
  req.start_x_m = 4.05, req.start_y_m = 4.02, req.goal_x_m = 7.0, req.goal_y_m = 7.0;
  auto strict = planner->Plan(profile, req);
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().code, ErrorCode::kNotFound);
  EXPECT_THAT(strict.error().message, HasSubstr("unreachable"));

  req.start_escape_radius_m = 0.5;  // the ring's outer faces are farther
  auto near = planner->Plan(profile, req);
  ASSERT_FALSE(near.ok());
  EXPECT_EQ(near.error().code, ErrorCode::kNotFound);

  req.start_escape_radius_m = 1.0;
  auto moved = planner->Plan(profile, req);
  ASSERT_TRUE(moved.ok()) << moved.error().ToString();
  const Eigen::Vector2d s(4.05, 4.02);
  const double moved_by = (g.Centroid(moved->faces.front()).head<2>() - s).norm();
  EXPECT_NEAR(moved->start_escape_m, moved_by, 1e-9);
  EXPECT_GT(moved->start_escape_m, 0.5);
  EXPECT_LE(moved->start_escape_m, 1.0);
  // The nearest passable centre outside the ring (Chebyshev distance > 0.6 m from (4, 4)),
  // by brute force over every face.
  double best = std::numeric_limits<double>::infinity();
  for (int32_t f = 0; f < g.face_count(); ++f) {
    const Eigen::Vector3d& c = g.Centroid(f);
    if (model.Passable(f) && std::max(std::abs(c.x() - 4.0), std::abs(c.y() - 4.0)) > 0.6) {
      best = std::min(best, (c.head<2>() - s).norm());
    }
  }
  EXPECT_NEAR(moved->start_escape_m, best, 1e-9);
  for (int32_t f : moved->faces) EXPECT_TRUE(model.Passable(f)) << f;

  // A goal that is unreachable from outside the ring too (inside another ring) stays an error.
  req.goal_x_m = 4.05, req.goal_y_m = 4.02;
  req.start_x_m = 7.0, req.start_y_m = 7.0;
  auto shut_goal = planner->Plan(profile, req);
  ASSERT_FALSE(shut_goal.ok());
  EXPECT_EQ(shut_goal.error().code, ErrorCode::kNotFound);
}

TEST(Planner, ReplanningReusesCachedCostsAndAllAlgorithmsAgree) {
  auto planner = Planner::Create(test::RandomMesh(60, 60, 0.5, 0.05, 0.1, 21));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance_slope");
  PlanRequest req;
  req.start_x_m = 2.0, req.start_y_m = 3.0, req.goal_x_m = 27.0, req.goal_y_m = 26.0;
  double cost = -1.0;
  for (auto algo :
       {SearchAlgorithm::kDijkstra, SearchAlgorithm::kAStar, SearchAlgorithm::kBoostDijkstra,
        SearchAlgorithm::kBoostAStar, SearchAlgorithm::kBidirectionalAStar}) {
    req.algorithm = algo;
    auto plan = planner->Plan(profile, req);
    ASSERT_TRUE(plan.ok()) << plan.error().ToString();
    if (cost < 0) {
      cost = plan->cost;
      EXPECT_GT(plan->costs_computed, 0);  // the first plan computes costs
    } else {
      EXPECT_NEAR(plan->cost, cost, 1e-9 * cost) << ToString(algo);
    }
    EXPECT_GT(plan->nodes_expanded, 0);
    EXPECT_GE(plan->timings.total_s, plan->timings.search_s);
  }
  req.algorithm = SearchAlgorithm::kAStar;
  auto again = planner->Plan(profile, req);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->costs_computed, 0);  // the Dijkstra runs touched everything A* needs
}

TEST(Planner, KeepsTheFootprintOffTheSimulatedRocks) {
  sim::WorldConfig config;
  config.seed = 4;
  config.size_m = 40.0;
  config.cell_m = 0.25;
  config.crater_count = 3;
  config.rock_abundance_k = 0.08;
  config.cliff_enabled = false;
  config.overhang_enabled = false;
  auto world = sim::GenerateWorld(config);
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  auto planner = Planner::Create(world->mesh);
  ASSERT_TRUE(planner.ok());
  ASSERT_TRUE(planner->graph().multi_level());  // rocks are closed meshes on the ground
  const CostProfile profile = Profile("distance_slope");
  int plans = 0;
  for (auto [sx, sy, gx, gy] : {std::array{3.0, 3.0, 37.0, 36.0}, std::array{3.0, 37.0, 36.0, 4.0},
                                std::array{20.0, 2.0, 21.0, 38.0}}) {
    sx = PassableXNear(*planner, profile, sx, sy, 20);
    gx = PassableXNear(*planner, profile, gx, gy, 20);
    PlanRequest req;
    req.start_x_m = sx, req.start_y_m = sy, req.goal_x_m = gx, req.goal_y_m = gy;
    auto plan = planner->Plan(profile, req);
    if (!plan.ok()) {
      ADD_FAILURE() << plan.error().ToString();
      continue;
    }
    ++plans;
    // Every rock taller than the step limit stays out of reach of the footprint: at least the
    // footprint radius less a face's size from the path (plan view).
    const double r = profile.limits.footprint_radius_m, face = config.cell_m;
    int tall = 0;
    for (const auto& rock : world->rocks) {
      if (rock.height_m < profile.limits.max_step_m + 0.1) continue;
      ++tall;
      const Eigen::Vector2d c(rock.x_m, rock.y_m);
      const double extent = std::max(rock.semi_axis_a_m, rock.semi_axis_b_m);
      for (size_t i = 1; i < plan->waypoints.size(); ++i) {
        const Eigen::Vector2d p = plan->waypoints[i - 1].point.head<2>();
        const Eigen::Vector2d q = plan->waypoints[i].point.head<2>();
        const double t =
            std::clamp((c - p).dot(q - p) / std::max((q - p).squaredNorm(), 1e-12), 0.0, 1.0);
        const double dist = (p + t * (q - p) - c).norm() - extent;
        EXPECT_GT(dist, r - face) << "run " << i << " passes " << dist << " m from a "
                                  << rock.height_m << " m rock at (" << rock.x_m << ", " << rock.y_m
                                  << ")";
      }
    }
    EXPECT_GE(tall, 3);
    // The path's points lie on the world's ground (the mesh is the world's surface).
    for (const auto& w : plan->waypoints) {
      auto h = world->GroundHeight(w.point.x(), w.point.y());
      ASSERT_TRUE(h.ok());
      EXPECT_NEAR(w.point.z(), *h, 0.05);
    }
    EXPECT_LE(plan->max_slope_rad, profile.limits.max_slope_rad);
    EXPECT_LT(plan->waypoints.size(), plan->raw_waypoints.size() / 4);
  }
  EXPECT_EQ(plans, 3);
}

// A single scan's mesh, as the terrain pipeline makes it by default (full resolution and
// decimated), carries a plan across its field of view: the reproduction scan (0.177°, from
// (20, 60) facing east on the default world) from 4 m to 28 m out, the planning benchmark's
// route. (With the raster discontinuity test on, this route did not exist: docs/terrain.md, "Why
// the raster test is not the default".)
TEST(Planner, PlansAcrossASingleSimulatedScanWithTheDefaultShadowFilters) {
  auto world = sim::GenerateWorld(sim::WorldConfig{});
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  sim::LidarConfig lc;
  lc.azimuth_step_rad = lc.elevation_step_rad = DegToRad(0.177);
  const sim::LidarSimulator lidar(*world, lc);
  auto base = sim::RoverPoseOnGround(*world, 20.0, 60.0, 0.0);
  ASSERT_TRUE(base.ok()) << base.error().ToString();
  auto scan = lidar.AcquireFromBase(*base, 1);
  ASSERT_TRUE(scan.ok()) << scan.error().ToString();
  ASSERT_GT(scan->size(), 45000u);
  const CostProfile profile = Profile("distance_slope");
  for (bool decimate : {false, true}) {
    SCOPED_TRACE(decimate ? "decimated" : "full resolution");
    terrain::TerrainMeshConfig tc;
    tc.decimate = decimate;
    auto mesh = terrain::BuildTerrainMesh(*scan, tc);
    ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
    EXPECT_EQ(mesh->removed_discontinuity, 0);  // the default: the paper's two filters
    auto planner = Planner::Create(mesh->mesh);
    ASSERT_TRUE(planner.ok()) << planner.error().ToString();
    // Start and goal on passable ground along +x from (24, 60) and (48, 58), as the benchmark
    // places them.
    PlanRequest req;
    req.start_x_m = PassableXNear(*planner, profile, 24.0, 60.0, 40), req.start_y_m = 60.0;
    req.goal_x_m = PassableXNear(*planner, profile, 48.0, 58.0, 40), req.goal_y_m = 58.0;
    auto plan = planner->Plan(profile, req);
    ASSERT_TRUE(plan.ok()) << plan.error().ToString();
    // Not shorter than the straight line, and not much longer on this open ground.
    const double straight = std::hypot(req.goal_x_m - req.start_x_m, 58.0 - 60.0);
    EXPECT_GE(plan->length_m, straight - 1e-6);
    EXPECT_LT(plan->length_m, 1.5 * straight);
    // The default grows the search from both ends. The start is 4 m from the scanner, where the
    // mesh is densest: a one-way A* grows from the goal (auto), and (each way on a fresh cost
    // model) finds the same optimal cost for a fraction of the faces costed.
    EXPECT_EQ(plan->direction, SearchDirection::kBoth);
    const PointLocator& locator = planner->locator();
    Searcher searcher(planner->graph().face_count());
    auto run = [&](SearchAlgorithm algorithm, SearchDirection d) {
      CostModel model(planner->graph(), profile);
      PlanRequest r = req;
      r.algorithm = algorithm;
      r.direction = d;
      auto p = PlanPath(model, locator, searcher, r);
      EXPECT_TRUE(p.ok()) << p.error().ToString();
      return std::make_tuple(p.ok() ? p->cost : 0.0, model.faces_computed(),
                             p.ok() ? p->direction : SearchDirection::kAuto);
    };
    const auto [forward_cost, forward_faces, forward_dir] =
        run(SearchAlgorithm::kAStar, SearchDirection::kForward);
    const auto [reverse_cost, reverse_faces, reverse_dir] =
        run(SearchAlgorithm::kAStar, SearchDirection::kReverse);
    const auto [auto_cost, auto_faces, auto_dir] =
        run(SearchAlgorithm::kAStar, SearchDirection::kAuto);
    const auto [both_cost, both_faces, both_dir] =
        run(SearchAlgorithm::kBidirectionalAStar, SearchDirection::kAuto);
    EXPECT_EQ(forward_dir, SearchDirection::kForward);
    EXPECT_EQ(reverse_dir, SearchDirection::kReverse);
    EXPECT_EQ(auto_dir, SearchDirection::kReverse);
    EXPECT_EQ(both_dir, SearchDirection::kBoth);
    EXPECT_EQ(auto_faces, reverse_faces);
    for (double c : {forward_cost, reverse_cost, both_cost}) {
      EXPECT_NEAR(c, plan->cost, 1e-9 * plan->cost);
    }
    // Measured, faces costed from the start / the goal / both ends: 65.5k / 13.1k / 15.1k at full
    // resolution, 6.1k / 3.4k / 4.1k decimated (the decimation thins the crowded ground near the
    // scanner most). Both ends: at least 3x fewer than from the start (1.25x decimated).
    EXPECT_LT(both_faces * (decimate ? 5 : 12), 4 * forward_faces)
        << "faces costed: forward " << forward_faces << ", both ends " << both_faces;
    const int64_t ratio_x2 = decimate ? 3 : 6;  // reverse: at least 1.5x, 3x
    EXPECT_LT(ratio_x2 * reverse_faces, 2 * forward_faces)
        << "faces costed: forward " << forward_faces << ", reverse " << reverse_faces;
  }
}

}  // namespace
}  // namespace terramesh::planning
