// Waypoints, simplification and segments: straight lines on flat ground, the shortest way round
// a disc obstacle, a brute-force check that no simplified run crosses an unsafe face, and the
// segment invariants.
#include "common/planning/path.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/planning/planner.hpp"
#include "tests/common/planning/test_meshes.hpp"

namespace terramesh::planning {
namespace {

CostProfile Profile(const std::string& spec) {
  auto p = ParseCostProfile(spec);
  EXPECT_TRUE(p.ok()) << p.error().ToString();
  return *p;
}

// Length of the plan-view segment p -> q inside triangle (a, b, c) (Cyrus-Beck clipping).
double OverlapLength(const Eigen::Vector2d& p, const Eigen::Vector2d& q, Eigen::Vector2d a,
                     Eigen::Vector2d b, Eigen::Vector2d c) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  if (cross(b - a, c - a) < 0) std::swap(b, c);
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = q - p;
  const Eigen::Vector2d v[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d e = v[(k + 1) % 3] - v[k];
    // Inside: cross(e, x - v_k) >= 0.
    const double num = cross(e, p - v[k]), den = cross(e, d);
    if (den == 0.0) {
      if (num < 0) return 0.0;
      continue;
    }
    const double t = -num / den;
    if (den > 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
  }
  return t1 > t0 ? (t1 - t0) * d.norm() : 0.0;
}

// Every face a run overlaps over a positive length must be passable (single-level meshes).
void ExpectRunsOnSafeGround(CostModel& model, const std::vector<Waypoint>& path) {
  const TerrainGraph& g = model.graph();
  const TriangleMesh& m = g.mesh();
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d p = path[i - 1].point.head<2>(), q = path[i].point.head<2>();
    for (int32_t f = 0; f < g.face_count(); ++f) {
      const Face& t = m.faces[static_cast<size_t>(f)];
      const double len = OverlapLength(p, q, m.vertices[static_cast<size_t>(t[0])].head<2>(),
                                       m.vertices[static_cast<size_t>(t[1])].head<2>(),
                                       m.vertices[static_cast<size_t>(t[2])].head<2>());
      if (len > 1e-9) {
        EXPECT_TRUE(model.Passable(f))
            << "run " << i << " crosses unsafe face " << f << " over " << len << " m";
      }
    }
  }
}

TEST(Simplify, FlatGroundBecomesOneStraightRun) {
  auto planner = Planner::Create(test::GridMesh(41, 41, 1.0, [](double, double) { return 0.0; }));
  ASSERT_TRUE(planner.ok());
  PlanRequest req;
  req.start_x_m = 2.2, req.start_y_m = 3.1, req.goal_x_m = 35.7, req.goal_y_m = 30.4;
  auto plan = planner->Plan(Profile("distance"), req);
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  ASSERT_EQ(plan->waypoints.size(), 2u);
  EXPECT_NEAR(plan->length_m, std::hypot(35.7 - 2.2, 30.4 - 3.1), 1e-9);
  EXPECT_GT(plan->raw_length_m, plan->length_m);
  EXPECT_GT(plan->raw_waypoints.size(), 40u);  // the saw-tooth of triangle centres
}

TEST(Simplify, GoesRoundADiscObstacleNearTheShortestPath) {
  // A 4 m-radius plateau 1 m high (steep rim) centred at (20, 20) on flat ground.
  const double R = 4.0;
  auto planner = Planner::Create(test::GridMesh(81, 81, 0.5, [&](double x, double y) {
    return std::hypot(x - 20.0, y - 20.0) < R ? 1.0 : 0.0;
  }));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance:footprint_radius_m=0.6");
  PlanRequest req;
  req.start_x_m = 5.0, req.start_y_m = 20.2, req.goal_x_m = 35.0, req.goal_y_m = 19.8;
  auto plan = planner->Plan(profile, req);
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  CostModel& model = planner->Model(profile);
  ExpectRunsOnSafeGround(model, plan->waypoints);
  EXPECT_LE(plan->length_m, plan->raw_length_m);
  // The shortest way round a disc of radius rho from points at a = 15 m either side of its
  // centre: two tangents and an arc. The steep rim spans r in [3.5, 4.5] m, so the path cannot go
  // round closer than 3.5 m; with the footprint (0.6 m) and the rim it should be within 6 % of the
  // way round at 5.1 m.
  auto around = [](double rho, double a) {
    return 2.0 * std::sqrt(a * a - rho * rho) + rho * (kPi - 2.0 * std::acos(rho / a));
  };
  EXPECT_GT(plan->length_m, around(3.5, 15.0));
  EXPECT_LT(plan->length_m, 1.06 * around(5.1, 15.0));
}

TEST(Simplify, NeverCrossesAnUnsafeFaceAndNeverLengthensOnRandomMeshes) {
  int plans = 0;
  for (uint64_t seed = 1; seed <= 25; ++seed) {
    TriangleMesh mesh = test::RandomMesh(30, 30, 1.0, 0.25, 0.1, seed);
    auto planner = Planner::Create(mesh);
    ASSERT_TRUE(planner.ok());
    // Random heights make ~15 % of the faces steeper than 25 degrees: scattered obstacles.
    const CostProfile profile =
        Profile(seed % 2 ? "distance:footprint_radius_m=0" : "distance_slope:footprint_radius_m=0");
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(1.0, 28.0);
    for (int q = 0; q < 4; ++q) {
      PlanRequest req;
      req.start_x_m = u(rng), req.start_y_m = u(rng), req.goal_x_m = u(rng), req.goal_y_m = u(rng);
      req.simplify_config.preserve_max_slope = q % 2 == 0;
      auto plan = planner->Plan(profile, req);
      if (!plan.ok()) continue;  // start or goal on an unsafe face, or cut off
      ++plans;
      CostModel& model = planner->Model(profile);
      ExpectRunsOnSafeGround(model, plan->raw_waypoints);
      ExpectRunsOnSafeGround(model, plan->waypoints);
      EXPECT_LE(plan->length_m, plan->raw_length_m + 1e-9);
      EXPECT_EQ(plan->waypoints.front().point, plan->raw_waypoints.front().point);
      EXPECT_EQ(plan->waypoints.back().point, plan->raw_waypoints.back().point);
      if (req.simplify_config.preserve_max_slope) {
        double raw_max = 0.0;
        for (const auto& w : plan->raw_waypoints) {
          raw_max = std::max(raw_max, planner->graph().SlopeRad(w.face));
        }
        EXPECT_LE(plan->max_slope_rad, raw_max + 1e-12);
      }
    }
  }
  EXPECT_GT(plans, 40);
}

TEST(Segments, CutIntoTwentyToThirtyMetresWithConsistentTotals) {
  auto planner = Planner::Create(test::GridMesh(121, 61, 1.0, [](double x, double y) {
    return 2.0 * std::sin(x / 15.0) * std::cos(y / 11.0);
  }));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance_slope");
  for (auto [min, max] : {std::pair{20.0, 30.0}, std::pair{10.0, 12.0}, std::pair{25.0, 25.0}}) {
    PlanRequest req;
    req.start_x_m = 3.3, req.start_y_m = 5.5, req.goal_x_m = 112.0, req.goal_y_m = 52.0;
    req.segments = {min, max};
    auto plan = planner->Plan(profile, req);
    ASSERT_TRUE(plan.ok()) << plan.error().ToString();
    const auto& segs = plan->segments;
    ASSERT_GE(segs.size(), 3u);
    double length = 0.0, cost = 0.0;
    for (size_t i = 0; i < segs.size(); ++i) {
      const PathSegment& s = segs[i];
      EXPECT_EQ(s.index, static_cast<int32_t>(i));
      if (i + 1 < segs.size()) {
        EXPECT_GE(s.length_m, min - 1e-9) << i;
        EXPECT_LE(s.length_m, max + 1e-9) << i;
        EXPECT_EQ(s.waypoints.back(), segs[i + 1].waypoints.front());
      } else {
        EXPECT_LE(s.length_m, max + 1e-9);
      }
      length += s.length_m;
      cost += s.cost;
      EXPECT_GE(s.cost, 0.0);
      // End pose: the last point, on the ground, heading along the last run.
      const Eigen::Vector3d& end = s.waypoints.back();
      const Eigen::Vector3d& before = s.waypoints[s.waypoints.size() - 2];
      EXPECT_EQ(s.end_x_m, end.x());
      EXPECT_EQ(s.end_y_m, end.y());
      EXPECT_NEAR(s.end_yaw_rad, std::atan2(end.y() - before.y(), end.x() - before.x()), 1e-12);
      // The waypoints stay on the straight runs; the pose's z is the ground under the end.
      auto faces = planner->locator().FacesAt(end.x(), end.y());
      ASSERT_FALSE(faces.empty());
      EXPECT_NEAR(s.end_z_m, planner->graph().HeightOnFace(faces[0], end.x(), end.y()), 1e-9);
      EXPECT_GT(s.max_slope_rad, 0.0);
      EXPECT_LE(s.max_slope_rad, DegToRad(25.0));
    }
    EXPECT_NEAR(length, plan->length_m, 1e-6);
    EXPECT_NEAR(cost, plan->cost, 1e-6 * plan->cost);
    EXPECT_EQ(segs.front().waypoints.front(), plan->waypoints.front().point);
    EXPECT_EQ(segs.back().waypoints.back(), plan->waypoints.back().point);
  }
}

TEST(Segments, RejectsABadConfig) {
  SegmentConfig bad{30.0, 20.0};
  EXPECT_FALSE(bad.Validate().ok());
  SegmentConfig zero{0.0, 0.0};
  EXPECT_FALSE(zero.Validate().ok());
  EXPECT_TRUE((SegmentConfig{0.0, 5.0}).Validate().ok());
}

}  // namespace
}  // namespace terramesh::planning

namespace terramesh::planning {
namespace {

TEST(Segments, APathNeedingMoreThanTheCapIsRefusedAtOnce) {
  auto planner = Planner::Create(test::GridMesh(121, 61, 1.0, [](double, double) { return 0.0; }));
  ASSERT_TRUE(planner.ok());
  const CostProfile profile = Profile("distance");
  PlanRequest req;
  req.start_x_m = 3.0, req.start_y_m = 5.0, req.goal_x_m = 113.0, req.goal_y_m = 5.0;  // 110 m
  // 1e-300 m segments would never end; the cap refuses them before any is cut.
  req.segments = {0.0, 1e-300};
  req.segments.max_segments = 1000;
  auto tiny = planner->Plan(profile, req);
  ASSERT_FALSE(tiny.ok());
  EXPECT_EQ(tiny.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(tiny.error().message.find("the limit is 1000"), std::string::npos)
      << tiny.error().message;
  // 0.1 m segments: 1,100 of them, over a cap of 1,000.
  req.segments = {0.0, 0.1};
  EXPECT_FALSE(planner->Plan(profile, req).ok());
  // Within the cap: ~110 segments of 1 m.
  req.segments = {1.0, 1.0};
  auto ok = planner->Plan(profile, req);
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_GE(ok->segments.size(), 110u);
  EXPECT_LE(ok->segments.size(), 112u);
  req.segments.max_segments = 100;
  EXPECT_FALSE(planner->Plan(profile, req).ok());
}

}  // namespace
}  // namespace terramesh::planning
