// `evaluate`'s metrics against analytic tracks (docs/estimation.md §8).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/core/pose.hpp"
#include "common/estimation/trajectory_eval.hpp"

namespace terramesh::estimation {
namespace {

std::vector<TrackPoint> Line(int n, double length_m, double scale) {
  std::vector<TrackPoint> t;
  for (int i = 0; i < n; ++i) {
    const double x = length_m * i / (n - 1);
    t.push_back(TrackPoint{0.1 * i, Eigen::Vector3d(scale * x, 0.0, 0.0), std::nullopt});
  }
  return t;
}

TEST(TrajectoryEval, UmeyamaRecoversARigidTransform) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 10.0);
  std::vector<Eigen::Vector3d> src, dst;
  const Eigen::Matrix3d R = RotationFromRollPitchYaw(0.2, -0.1, 2.0);
  const Eigen::Vector3d t(5, -3, 2);
  for (int i = 0; i < 50; ++i) {
    src.emplace_back(n(rng), n(rng), n(rng));
    dst.push_back(R * src.back() + t);
  }
  const RigidAlignment a3 = UmeyamaAlign(src, dst, 3);
  EXPECT_TRUE(a3.R.isApprox(R, 1e-9));
  EXPECT_TRUE(a3.t.isApprox(t, 1e-9));
  // 2-D: a rotation about z only.
  for (auto& d : dst) d = RotationFromRollPitchYaw(0, 0, 2.0) * (d - t);
  for (size_t i = 0; i < src.size(); ++i) {
    dst[i] = RotationFromRollPitchYaw(0, 0, -0.7) * src[i] + Eigen::Vector3d(1, 2, 0);
  }
  const RigidAlignment a2 = UmeyamaAlign(src, dst, 2);
  EXPECT_NEAR(a2.yaw_rad, -0.7, 1e-12);
  EXPECT_NEAR(a2.t.x(), 1.0, 1e-9);
  EXPECT_NEAR(a2.t.y(), 2.0, 1e-9);
}

TEST(TrajectoryEval, ARigidlyMovedCopyHasNoError) {
  std::vector<TrackPoint> ref, est;
  const Eigen::Matrix3d R = RotationFromRollPitchYaw(0, 0, 1.1);
  for (int i = 0; i <= 400; ++i) {
    const double a = 2 * kPi * i / 400.0;
    const Eigen::Vector3d p(20 * std::cos(a), 20 * std::sin(a), 0.5 * std::sin(3 * a));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(a + kPi / 2, Eigen::Vector3d::UnitZ()));
    ref.push_back(TrackPoint{0.1 * i, p, q});
    est.push_back(TrackPoint{0.1 * i, R * p + Eigen::Vector3d(3, 4, 0), Eigen::Quaterniond(R) * q});
  }
  auto ev = EvaluateTrajectory(est, ref);
  ASSERT_TRUE(ev.ok()) << ev.error().ToString();
  EXPECT_EQ(ev->matched, 401);
  EXPECT_LT(ev->ate_2d.rmse_m, 1e-9);
  EXPECT_LT(ev->ate_3d.rmse_m, 1e-9);
  EXPECT_NEAR(ev->ate_2d.alignment.yaw_rad, -1.1, 1e-9);
  EXPECT_EQ(ev->heading_reference, "attitude");
  EXPECT_LT(ev->heading_rmse_deg, 1e-7);
  EXPECT_LT(ev->final_error_m, 1e-9);
  EXPECT_NEAR(ev->distance_m, 2 * kPi * 20, 0.5);
  EXPECT_LT(ev->rpe[0].rmse_m, 1e-9);
}

TEST(TrajectoryEval, AScaleErrorHasItsAnalyticErrors) {
  // x_est = (1 + ε) x on a straight 200 m line: after the best rigid fit the error is ε (x − x̄),
  // so ATE = ε σ_x, RPE(d) = ε d, final error = ε L / 2.
  const double eps = 0.01, L = 200.0;
  const int n = 2001;
  auto ev = EvaluateTrajectory(Line(n, L, 1.0 + eps), Line(n, L, 1.0));
  ASSERT_TRUE(ev.ok()) << ev.error().ToString();
  double sx2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = L * i / (n - 1) - L / 2;
    sx2 += x * x;
  }
  EXPECT_NEAR(ev->ate_2d.rmse_m, eps * std::sqrt(sx2 / n), 1e-9);
  EXPECT_NEAR(ev->rpe[0].rmse_m, eps * 10.0, 1e-9);
  EXPECT_NEAR(ev->rpe[0].rmse_percent, 100 * eps, 1e-7);
  EXPECT_NEAR(ev->rpe[1].rmse_m, eps * 100.0, 1e-9);
  EXPECT_NEAR(ev->final_error_m, eps * L / 2, 1e-9);
  EXPECT_NEAR(ev->final_error_percent, 100 * eps / 2, 1e-7);
  EXPECT_EQ(ev->heading_reference, "course");
  EXPECT_LT(ev->heading_rmse_deg, 1e-9);
}

TEST(TrajectoryEval, AHeadingDriftShowsInTheCourse) {
  // The estimate turns at 0.1 deg/m more than the reference (a straight line): its course error
  // grows linearly; the RMS over the 1-m steps of 100 m is known.
  std::vector<TrackPoint> ref, est;
  double x = 0, y = 0;
  const double k = DegToRad(0.1);
  for (int i = 0; i <= 1000; ++i) {
    const double s = 0.1 * i;
    ref.push_back(TrackPoint{0.1 * i, Eigen::Vector3d(s, 0, 0), std::nullopt});
    est.push_back(TrackPoint{0.1 * i, Eigen::Vector3d(x, y, 0), std::nullopt});
    x += 0.1 * std::cos(k * (s + 0.05));
    y += 0.1 * std::sin(k * (s + 0.05));
  }
  auto ev = EvaluateTrajectory(est, ref);
  ASSERT_TRUE(ev.ok());
  EXPECT_GT(ev->heading_rmse_deg, 1.0);  // ±5 deg about the aligned mean
  EXPECT_LT(ev->heading_rmse_deg, 5.0);
  EXPECT_GT(ev->ate_2d.rmse_m, 0.5);
}

TEST(TrajectoryEval, MatchesByTimeAndRefusesDisjointTracks) {
  std::vector<TrackPoint> est = Line(11, 10, 1.0), ref = Line(11, 10, 1.0);
  for (auto& p : ref) p.t_s += 100.0;
  auto ev = EvaluateTrajectory(est, ref);
  ASSERT_FALSE(ev.ok());
  EXPECT_NE(ev.error().message.find("same clock"), std::string::npos);
  // Reference at mid-samples: interpolated.
  ref = Line(11, 10, 1.0);
  for (auto& p : ref) {
    p.t_s += 0.05;
    p.p_m.x() += 0.5;
  }
  ev = EvaluateTrajectory(est, ref);
  ASSERT_TRUE(ev.ok());
  EXPECT_EQ(ev->matched, 10);
  EXPECT_LT(ev->ate_2d.rmse_m, 1e-12);
}

}  // namespace
}  // namespace terramesh::estimation
