#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/registration/features.hpp"
#include "common/registration/icp.hpp"
#include "common/registration/rigid_fit.hpp"
#include "tests/common/registration/synthetic_scene.hpp"

namespace terramesh::registration {
namespace {

using test::MastPose;
using test::RollingTerrain;
using test::ScanHeightField;

double AngleDeg(const Pose3& a, const Pose3& b) {
  return RadToDeg(RotationAngleBetween(a.linear(), b.linear()));
}
double DistM(const Pose3& a, const Pose3& b) { return (a.translation() - b.translation()).norm(); }

FeatureCloud Features(const test::SyntheticScan& s) {
  auto f = ComputeFeatures(s.points_scanner, Eigen::Vector3d::Zero(), {});
  TM_CHECK(f.ok()) << f.error().ToString();
  return std::move(f).value();
}

TEST(RigidFit, PointToPointRecoversAKnownTransformExactly) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const Pose3 T = MakePose(1.0, -2.0, 0.5, 0.3, -0.2, 1.1);
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 50; ++i) {
    a.emplace_back(u(rng), u(rng), u(rng));
    b.push_back(T * a.back());
  }
  const Pose3 fit = FitRigidPointToPoint(a, b);
  EXPECT_LT((fit.matrix() - T.matrix()).norm(), 1e-10);
}

TEST(RigidFit, PointToPlaneStepIsExactForSmallMotionsToFirstOrder) {
  // Points on three planes (a corner); the step from exact correspondences shrinks the error by
  // orders of magnitude (Gauss–Newton is quadratic near the solution).
  std::vector<Eigen::Vector3d> q, n;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      q.emplace_back(0.3 * i, 0.3 * j, 0.0);
      n.emplace_back(0, 0, 1);
      q.emplace_back(0.0, 0.3 * i, 0.3 * j);
      n.emplace_back(1, 0, 0);
      q.emplace_back(0.3 * i, 0.0, 0.3 * j);
      n.emplace_back(0, 1, 0);
    }
  }
  const Pose3 T = MakePose(0.02, -0.01, 0.015, 0.01, -0.008, 0.012);
  std::vector<Eigen::Vector3d> x;
  for (const auto& p : q) x.push_back(T * p);
  auto error = [&](const std::vector<Eigen::Vector3d>& pts) {
    double e = 0.0;
    for (size_t i = 0; i < pts.size(); ++i) e = std::max(e, (pts[i] - q[i]).norm());
    return e;
  };
  const double e0 = error(x);
  Pose3 total = Pose3::Identity();
  std::vector<double> errors;
  for (int step = 0; step < 2; ++step) {
    total = PointToPlaneStep(x, q, n) * total;
    for (size_t i = 0; i < x.size(); ++i) x[i] = total * (T * q[i]);
    errors.push_back(error(x));
  }
  EXPECT_LT(errors[0], 0.02 * e0);
  EXPECT_LT(errors[1], 1e-6);
}

// Two scans of one terrain from two rover positions; the true T_target_source is
// T_world_target⁻¹ T_world_source. Every method converges from 1 m / 10° (the bound:
// ≤ 2 cm, ≤ 0.2°) on noiseless data, forward and inverse.
class IcpOnTerrain : public ::testing::TestWithParam<IcpMethod> {};

TEST_P(IcpOnTerrain, ConvergesFrom1mAnd10Degrees) {
  const auto h = RollingTerrain(21);
  test::RasterConfig rc;
  rc.noise_sigma_m = 0.005;
  const auto src = ScanHeightField(h, MastPose(h, 0.0, 0.0, 0.0), rc);
  rc.noise_seed = 8;
  const auto tgt = ScanHeightField(h, MastPose(h, 1.5, 1.0, DegToRad(8.0)), rc);
  ASSERT_GT(src.points_scanner.size(), 3000u);
  const Pose3 truth = tgt.T_world_scanner.inverse() * src.T_world_scanner;
  const FeatureCloud fs = Features(src), ft = Features(tgt);
  IcpConfig cfg;
  cfg.method = GetParam();
  auto target = IcpTarget::Build(ft, cfg);
  ASSERT_TRUE(target.ok());
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 4; ++trial) {
    const Pose3 init = test::RandomPerturbation(rng, 1.0, DegToRad(10.0)) * truth;
    auto r = Register(fs, *target, init, cfg);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_TRUE(r->converged) << ToString(r->termination);
    EXPECT_LT(DistM(r->T_target_source, truth), 0.02) << "trial " << trial;
    EXPECT_LT(AngleDeg(r->T_target_source, truth), 0.2) << "trial " << trial;
    EXPECT_GT(r->inlier_ratio, 0.2);
    EXPECT_LT(r->rms_plane_m, 0.02);
    EXPECT_FALSE(r->health.degenerate) << r->health.summary;
  }
  // The inverse problem: target onto source.
  auto back = Register(ft, fs, truth.inverse(), cfg);
  ASSERT_TRUE(back.ok());
  EXPECT_LT(DistM(back->T_target_source, truth.inverse()), 0.02);
  EXPECT_LT(AngleDeg(back->T_target_source, truth.inverse()), 0.2);
}

INSTANTIATE_TEST_SUITE_P(Methods, IcpOnTerrain,
                         ::testing::Values(IcpMethod::kSevenD, IcpMethod::kPointToPlane),
                         [](const auto& p) { return std::string(ToString(p.param)); });

// Point-to-point ICP (and the paper's closed-form fit) is exact when the clouds sample the same
// points: a cloud registered onto a rigidly moved copy of itself.
TEST(Icp, PointToPointIsExactOnIdenticalSampling) {
  const auto h = RollingTerrain(21);
  test::RasterConfig rc;
  rc.rows = rc.cols = 60;
  const auto src = ScanHeightField(h, MastPose(h, 0.0, 0.0, 0.0), rc);
  const FeatureCloud fs = Features(src);
  const Pose3 truth = MakePose(0.05, -0.03, 0.01, 0.002, -0.003, DegToRad(0.5));
  for (const auto& [method, objective] :
       {std::pair{IcpMethod::kPointToPoint, IcpObjective::kPointToPoint},
        std::pair{IcpMethod::kSevenD, IcpObjective::kPointToPoint}}) {
    IcpConfig cfg;
    cfg.method = method;
    cfg.seven_d_objective = objective;
    cfg.max_iterations = 300;  // the closed form converges linearly on smooth ground
    auto r = Register(fs, TransformCloud(fs, truth), Pose3::Identity(), cfg);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->converged) << ToString(r->termination);
    EXPECT_LT(DistM(r->T_target_source, truth), 1e-6);
    EXPECT_LT(AngleDeg(r->T_target_source, truth), 1e-5);
    EXPECT_LT(r->rms_m, 1e-6);
  }
}

// The known weakness the issue names: with two viewpoints the samples do not coincide, and the
// point-to-point optimum is biased toward superposing the scans' sampling patterns. From 0.2 m /
// 2° of the truth it drifts decimetres away, where point-to-plane stays within 2 cm.
TEST(Icp, PointToPointIsBiasedOnTwoViewTerrain) {
  const auto h = RollingTerrain(21);
  const auto src = ScanHeightField(h, MastPose(h, 0.0, 0.0, 0.0));
  const auto tgt = ScanHeightField(h, MastPose(h, 1.5, 1.0, DegToRad(8.0)));
  const Pose3 truth = tgt.T_world_scanner.inverse() * src.T_world_scanner;
  const Pose3 init = MakePose(0.15, -0.1, 0.05, 0.01, 0.02, DegToRad(1.5)) * truth;
  IcpConfig point, plane;
  point.method = IcpMethod::kPointToPoint;
  plane.method = IcpMethod::kPointToPlane;
  auto rp = Register(Features(src), Features(tgt), init, point);
  auto rq = Register(Features(src), Features(tgt), init, plane);
  ASSERT_TRUE(rp.ok() && rq.ok());
  EXPECT_GT(DistM(rp->T_target_source, truth), 0.2);
  EXPECT_LT(DistM(rq->T_target_source, truth), 0.02);
}

// Parallel loops and parallel sums (fixed blocks, added in order) give the serial result bit for
// bit, for every method and thread count: the pose, every iteration's pose and cost, the counts,
// the residuals and the health report.
TEST(Icp, ThreadsGiveTheSerialResult) {
  const auto h = RollingTerrain(5);
  const auto src = ScanHeightField(h, MastPose(h, 0.0, 0.0, 0.0));
  const auto tgt = ScanHeightField(h, MastPose(h, 1.0, 0.5, 0.1));
  const Pose3 truth = tgt.T_world_scanner.inverse() * src.T_world_scanner;
  const Pose3 init = MakePose(0.3, -0.2, 0.1, 0.02, 0.01, -0.05) * truth;
  ASSERT_GT(Features(tgt).size(), 4096u);  // the target tree is two halves
  for (IcpMethod method :
       {IcpMethod::kSevenD, IcpMethod::kPointToPlane, IcpMethod::kPointToPoint}) {
    SCOPED_TRACE(std::string(ToString(method)));
    IcpConfig a;
    a.method = method;
    a.max_iterations = 25;
    auto ra = Register(Features(src), Features(tgt), init, a);
    ASSERT_TRUE(ra.ok());
    for (int threads : {2, 3}) {
      IcpConfig b = a;
      b.threads = threads;
      auto rb = Register(Features(src), Features(tgt), init, b);
      ASSERT_TRUE(rb.ok());
      EXPECT_EQ(ra->iterations, rb->iterations);
      EXPECT_EQ(ra->inliers, rb->inliers);
      EXPECT_EQ(ra->T_target_source.matrix(), rb->T_target_source.matrix());
      EXPECT_EQ(ra->mse_history_m2, rb->mse_history_m2);
      EXPECT_EQ(ra->step_cost_change, rb->step_cost_change);
      ASSERT_EQ(ra->pose_history.size(), rb->pose_history.size());
      for (size_t k = 0; k < ra->pose_history.size(); ++k) {
        EXPECT_EQ(ra->pose_history[k].matrix(), rb->pose_history[k].matrix()) << k;
      }
      EXPECT_EQ(ra->rms_m, rb->rms_m);
      EXPECT_EQ(ra->rms_plane_m, rb->rms_plane_m);
      EXPECT_EQ(ra->max_distance_m, rb->max_distance_m);
      EXPECT_EQ(ra->health.information, rb->health.information);
    }
  }
}

// The target's median spacing (Zhang's D) comes with its features, and is the value
// IcpTarget::Build computes itself when the cloud does not carry it.
TEST(Icp, TargetSpacingFromTheFeaturesIsTheOneComputed) {
  const auto h = RollingTerrain(5);
  const FeatureCloud t = Features(ScanHeightField(h, MastPose(h, 1.0, 0.5, 0.1)));
  ASSERT_GT(t.median_spacing_m, 0.0);
  FeatureCloud bare = t;
  bare.median_spacing_m = 0.0;
  auto a = IcpTarget::Build(t, IcpConfig{});
  auto b = IcpTarget::Build(bare, IcpConfig{});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->median_spacing_m(), b->median_spacing_m());
  EXPECT_EQ(a->median_spacing_m(), t.median_spacing_m);
  EXPECT_EQ(Subsample(t, 2).median_spacing_m, 0.0);  // a subsample's spacing is another
  EXPECT_EQ(TransformCloud(t, MakePose(1, 2, 3, 0.1, 0.2, 0.3)).median_spacing_m,
            t.median_spacing_m);
}

// Zhang's rejection drops matches from source points that have no counterpart: a source with
// 30 % extra points in the air above the ground (dust, a mast, the rover itself) still registers,
// and those points are not inliers.
TEST(Icp, ZhangRejectionIgnoresPointsWithoutCounterpart) {
  const auto h = RollingTerrain(9);
  const auto src = ScanHeightField(h, MastPose(h, 0.0, 0.0, 0.0));
  const auto tgt = ScanHeightField(h, MastPose(h, 0.5, 0.5, 0.05));
  const Pose3 truth = tgt.T_world_scanner.inverse() * src.T_world_scanner;
  FeatureCloud fs = Features(src);
  const size_t clean = fs.size();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0), up(1.0, 6.0);
  for (size_t i = 0; i < clean * 3 / 10; ++i) {
    fs.points.emplace_back(u(rng) + 12.0, u(rng), up(rng));
    fs.normals.emplace_back(0, 0, 1);
    fs.curvature.push_back(0.1);
  }
  IcpConfig cfg;
  auto r = Register(fs, Features(tgt), MakePose(0.4, 0.3, 0.0, 0.0, 0.0, 0.08) * truth, cfg);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(DistM(r->T_target_source, truth), 0.02);
  EXPECT_LT(AngleDeg(r->T_target_source, truth), 0.2);
  EXPECT_LT(r->inliers, static_cast<int64_t>(clean));
}

TEST(Icp, BadInputAndConfigAreErrors) {
  FeatureCloud empty, one;
  one.points = {{0, 0, 0}};
  one.normals = {{0, 0, 1}};
  one.curvature = {0.0};
  EXPECT_FALSE(Register(empty, one, Pose3::Identity(), {}).ok());
  IcpConfig bad;
  bad.max_iterations = 0;
  const auto r = Register(one, one, Pose3::Identity(), bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_iterations"), std::string::npos);
  EXPECT_FALSE(ParseIcpMethod("gicp").ok());
  EXPECT_EQ(*ParseIcpMethod("icp7"), IcpMethod::kSevenD);
}

TEST(Icp, TooFewMatchesIsReportedNotHidden) {
  FeatureCloud a;
  for (int i = 0; i < 20; ++i) {
    a.points.emplace_back(0.1 * i, 0.0, 0.0);
    a.normals.emplace_back(0, 0, 1);
    a.curvature.push_back(0.0);
  }
  FeatureCloud b = TransformCloud(a, MakePose(100.0, 0, 0, 0, 0, 0));
  IcpConfig cfg;
  cfg.initial_max_distance_m = 1.0;
  auto r = Register(a, b, Pose3::Identity(), cfg);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->converged);
  EXPECT_EQ(r->termination, IcpTermination::kTooFewMatches);
}

}  // namespace
}  // namespace terramesh::registration
