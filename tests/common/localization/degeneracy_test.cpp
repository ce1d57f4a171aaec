// Degeneracy-aware fixes on common/sim worlds scanned by the simulated ILRIS-3D (5 mm noise):
// a flat plain (free: x, y, yaw), a straight trench (free: its axis) and a crater field (nothing
// free). The odometry is off by a known error; the fix keeps it in the free directions, corrects
// the others to the simulator's truth, and its covariance keeps the prior's in the free ones.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/localization/fix_gate.hpp"
#include "common/localization/localizer.hpp"
#include "tests/common/localization/sim_scenes.hpp"

namespace terramesh::localization {
namespace {

double HorizontalDist(const Pose3& a, const Pose3& b) {
  return (a.translation() - b.translation()).head<2>().norm();
}
double TiltDeg(const Pose3& a, const Pose3& b) {
  // The angle between the two bodies' z axes: roll and pitch, not yaw.
  return RadToDeg(std::acos(
      std::clamp((a.linear() * Eigen::Vector3d::UnitZ()).dot(b.linear() * Eigen::Vector3d::UnitZ()),
                 -1.0, 1.0)));
}
double YawDiffDeg(const Pose3& a, const Pose3& b) {
  return RadToDeg(std::abs(WrapAngle(YawOf(a) - YawOf(b))));
}

// The odometry's error, applied about the base: 0.4 m east, 0.3 m south, 8 cm up, 0.3° of roll,
// -0.4° of pitch and 1.5° of yaw (inside the fix gate's 2° heading gate).
Pose3 OdometryError(const Pose3& T_map_base_true) {
  const Pose3 e = MakePose(0.4, -0.3, 0.08, DegToRad(0.3), DegToRad(-0.4), DegToRad(1.5));
  const Eigen::Vector3d p = T_map_base_true.translation();
  Pose3 about_base = Pose3::Identity();
  about_base.linear() = e.linear();
  about_base.translation() = p + e.translation() - e.linear() * p;
  return about_base * T_map_base_true;
}

FixPrior PriorAt(const Pose3& T_map_base) {
  FixPrior prior;
  prior.T_map_base = T_map_base;
  prior.covariance.diagonal() << 0.09, 0.16, 0.01, 1e-4, 1e-4, std::pow(DegToRad(4.0), 2);
  return prior;
}

struct Outcome {
  LocalizationResult result;
  FixVerdict verdict;
  Pose3 T_map_base_true, T_map_base_odometry;
  Pose3 T_map_base_registered;  // the ICP's, before the remapping
};

// Builds a map from scans at `map_views` (true poses), then localises a scan taken at `view`
// from the odometry's wrong pose, and judges the fix.
Outcome LocaliseOn(const sim::World& world, const std::vector<Eigen::Vector3d>& map_views,
                   const Eigen::Vector3d& view, bool remap = true) {
  const sim::LidarSimulator lidar(world, sim::LidarConfig{});
  const test::SimMap sm = test::BuildSimMap(world, lidar, map_views, 300);
  auto index = MapIndex::Build(sm.map);
  TM_CHECK(index.ok()) << index.error().ToString();
  auto base = sim::RoverPoseOnGround(world, view.x(), view.y(), view.z());
  TM_CHECK(base.ok()) << base.error().ToString();
  auto scan = lidar.AcquireFromBase(*base, 77);
  TM_CHECK(scan.ok()) << scan.error().ToString();
  Outcome out;
  out.T_map_base_true = *base;
  out.T_map_base_odometry = OdometryError(*base);
  const Pose3 T_base_scanner = base->inverse() * *scan->T_map_scanner_true;
  LocalizationConfig lc;
  lc.icp.method = registration::IcpMethod::kPointToPlane;  // as the rover localises
  const FixGateConfig gate;
  lc.icp.remap_min_eigenvalue = remap ? gate.min_constraint_eigenvalue : 0.0;
  lc.scan_stride = 2;
  auto r = LocalizeScan(scan->points_scanner, out.T_map_base_odometry * T_base_scanner, *index, lc);
  TM_CHECK(r.ok()) << r.error().ToString();
  out.result = std::move(r).value();
  out.verdict = EvaluateFix(out.result, PriorAt(out.T_map_base_odometry), 20.0, gate);
  out.T_map_base_registered = out.verdict.T_map_scanner_registered * T_base_scanner.inverse();
  const Pose3& registered = out.T_map_base_registered;
  std::printf(
      "%s\n  registered base off the odometry by %.3f m, %.2f deg of yaw; the fix by %.3f m\n",
      out.verdict.summary.c_str(),
      (registered.translation() - out.T_map_base_odometry.translation()).norm(),
      RadToDeg(std::abs(WrapAngle(YawOf(registered) - YawOf(out.T_map_base_odometry)))),
      (out.verdict.T_map_base.translation() - out.T_map_base_odometry.translation()).norm());
  return out;
}

sim::WorldConfig Plain() {
  sim::WorldConfig w;
  w.seed = 5;
  w.size_m = 60.0;
  w.relief_amplitude_m = 0.0;  // no rolling ground, no roughness
  w.crater_count = 0;
  w.rock_abundance_k = 0.0;
  w.cliff_enabled = false;
  w.overhang_enabled = false;
  return w;
}

TEST(Degeneracy, FlatPlainKeepsTheOdometryInXYAndYaw) {
  auto world = sim::GenerateWorld(Plain());
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  const Outcome o = LocaliseOn(*world, {{20.0, 20.0, 0.0}, {22.0, 18.0, DegToRad(20.0)}},
                               {24.0, 21.0, DegToRad(10.0)});
  const FixVerdict& v = o.verdict;
  ASSERT_TRUE(v.accepted) << v.summary;
  EXPECT_EQ(v.constrained_directions, 3) << v.eigenvalues.transpose();
  EXPECT_EQ(v.free_axes, (std::vector<std::string>{"x", "y", "yaw"})) << v.summary;
  // Free: the odometry's x, y and yaw are kept (to the noise's share in the free directions)...
  EXPECT_NEAR(v.T_map_base.translation().x(), o.T_map_base_odometry.translation().x(), 0.005);
  EXPECT_NEAR(v.T_map_base.translation().y(), o.T_map_base_odometry.translation().y(), 0.005);
  EXPECT_LT(YawDiffDeg(v.T_map_base, o.T_map_base_odometry), 0.02);
  // ... and z, roll and pitch are the truth's.
  EXPECT_NEAR(v.T_map_base.translation().z(), o.T_map_base_true.translation().z(), 0.01);
  EXPECT_LT(TiltDeg(v.T_map_base, o.T_map_base_true), 0.05);
  EXPECT_GT(TiltDeg(o.T_map_base_odometry, o.T_map_base_true), 0.45);
  // The covariance says so: the prior's sigma in x and y, the fix's in z.
  EXPECT_NEAR(v.covariance(0, 0), 0.09, 1e-6);
  EXPECT_NEAR(v.covariance(1, 1), 0.16, 1e-6);
  EXPECT_NEAR(std::sqrt(v.covariance(2, 2)), FixGateConfig{}.fix_position_sigma_m, 1e-3);
  EXPECT_NEAR(v.position_sigma_m, 0.4, 1e-6);
  EXPECT_NEAR(v.yaw_sigma_rad, DegToRad(4.0), DegToRad(0.05));
}

// Solution remapping inside the ICP (Zhang et al.'s, on each step) is what lets it settle on the
// plain: without it the steps wander in the free directions until the iteration cap.
TEST(Degeneracy, FlatPlainNeedsTheRemappedSteps) {
  auto world = sim::GenerateWorld(Plain());
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  const std::vector<Eigen::Vector3d> map = {{20.0, 20.0, 0.0}, {22.0, 18.0, DegToRad(20.0)}};
  const Eigen::Vector3d view(24.0, 21.0, DegToRad(10.0));
  const Outcome remapped = LocaliseOn(*world, map, view, true);
  const Outcome plain = LocaliseOn(*world, map, view, false);
  EXPECT_LT(YawDiffDeg(remapped.T_map_base_registered, remapped.T_map_base_odometry), 0.01);
  EXPECT_LT(remapped.result.icp.iterations, 10);
  EXPECT_GT(YawDiffDeg(plain.T_map_base_registered, plain.T_map_base_odometry), 0.3);
  EXPECT_EQ(plain.result.icp.iterations, 60);
  EXPECT_EQ(plain.verdict.refusal, FixRefusal::kNotConverged) << plain.verdict.summary;
}

// A straight trench along map x, 6 m wide at the floor and 2 m deep with 45° walls, as a DEM.
sim::World Trench() {
  const double cell = 0.25;
  const int32_t n = 241;  // 60 m
  std::vector<float> h(static_cast<size_t>(n) * static_cast<size_t>(n));
  for (int32_t row = 0; row < n; ++row) {
    const double y = (n - 1 - row) * cell;
    const double d = std::abs(y - 30.0);
    const double z = d < 3.0 ? -2.0 : (d < 5.0 ? -2.0 + (d - 3.0) : 0.0);
    for (int32_t col = 0; col < n; ++col) {
      h[static_cast<size_t>(row) * static_cast<size_t>(n) + static_cast<size_t>(col)] =
          static_cast<float>(z);
    }
  }
  auto w = sim::WorldFromHeightmap(h, n, n, cell);
  TM_CHECK(w.ok()) << w.error().ToString();
  return std::move(w).value();
}

TEST(Degeneracy, TrenchKeepsTheOdometryAlongItsAxis) {
  const sim::World world = Trench();
  const Outcome o =
      LocaliseOn(world, {{10.0, 30.0, 0.0}, {13.0, 30.5, DegToRad(-3.0)}}, {16.0, 29.8, 0.03});
  const FixVerdict& v = o.verdict;
  ASSERT_TRUE(v.accepted) << v.summary;
  EXPECT_EQ(v.constrained_directions, 5) << v.eigenvalues.transpose();
  EXPECT_EQ(v.free_axes, (std::vector<std::string>{"x"})) << v.summary;
  EXPECT_NEAR(v.T_map_base.translation().x(), o.T_map_base_odometry.translation().x(), 0.005);
  EXPECT_NEAR(v.T_map_base.translation().y(), o.T_map_base_true.translation().y(), 0.03);
  EXPECT_NEAR(v.T_map_base.translation().z(), o.T_map_base_true.translation().z(), 0.02);
  EXPECT_LT(YawDiffDeg(v.T_map_base, o.T_map_base_true), 0.2);
  EXPECT_LT(TiltDeg(v.T_map_base, o.T_map_base_true), 0.1);
  EXPECT_NEAR(v.covariance(0, 0), 0.09, 1e-6);  // the prior's along the axis
  EXPECT_NEAR(v.position_sigma_m, 0.3, 1e-3);
}

TEST(Degeneracy, CraterFieldIsCorrectedInEveryDirection) {
  sim::WorldConfig w = test::SmallWorldConfig(3);
  w.crater_count = 40;
  w.crater_max_diameter_m = 12.0;
  auto world = sim::GenerateWorld(w);
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  const Outcome o = LocaliseOn(*world, {{12.0, 12.0, DegToRad(45.0)}, {20.0, 10.0, DegToRad(70.0)}},
                               {16.0, 15.0, DegToRad(55.0)});
  const FixVerdict& v = o.verdict;
  ASSERT_TRUE(v.accepted) << v.summary;
  EXPECT_EQ(v.constrained_directions, 6) << v.eigenvalues.transpose();
  EXPECT_TRUE(v.free_axes.empty()) << v.summary;
  EXPECT_LT(HorizontalDist(v.T_map_base, o.T_map_base_true), 0.05);
  EXPECT_NEAR(v.T_map_base.translation().z(), o.T_map_base_true.translation().z(), 0.02);
  EXPECT_LT(YawDiffDeg(v.T_map_base, o.T_map_base_true), 0.3);
  EXPECT_LT(TiltDeg(v.T_map_base, o.T_map_base_true), 0.1);
  EXPECT_NEAR(v.position_sigma_m, FixGateConfig{}.fix_position_sigma_m, 1e-6);
}

}  // namespace
}  // namespace terramesh::localization
