// The fix gate on constructed registrations with known answers: good and bad fits, each threshold
// named, and the degeneracy-aware remapping on scenes whose free directions are known in closed
// form (a plane: x, y, yaw; a straight trench: its axis; a corner of three planes: none).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/localization/fix_gate.hpp"
#include "common/localization/health_policy.hpp"
#include "common/registration/health.hpp"

namespace terramesh::localization {
namespace {

struct Surface {
  std::vector<Eigen::Vector3d> points;   // map frame, at the solution
  std::vector<Eigen::Vector3d> normals;  // unit
};

void AddPatch(Surface& s, const Eigen::Vector3d& origin, const Eigen::Vector3d& a,
              const Eigen::Vector3d& b, const Eigen::Vector3d& normal, int n) {
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      s.points.push_back(origin + a * (i + 0.5) / n + b * (j + 0.5) / n);
      s.normals.push_back(normal.normalized());
    }
  }
}

// Ground z = 0 from 3 to 15 m ahead of the base (at the origin) and 6 m to either side.
Surface Plane() {
  Surface s;
  AddPatch(s, {3, -6, 0}, {12, 0, 0}, {0, 12, 0}, {0, 0, 1}, 40);
  return s;
}
// A straight trench along x: a 2 m floor and two walls at 45°.
Surface TrenchAlongX() {
  Surface s;
  AddPatch(s, {3, -1, 0}, {12, 0, 0}, {0, 2, 0}, {0, 0, 1}, 30);
  AddPatch(s, {3, 1, 0}, {12, 0, 0}, {0, 2, 2}, {0, -1, 1}, 30);
  AddPatch(s, {3, -1, 0}, {12, 0, 0}, {0, -2, 2}, {0, 1, 1}, 30);
  return s;
}
// Ground and two walls: every direction constrained.
Surface Corner() {
  Surface s = Plane();
  AddPatch(s, {15, -6, 0}, {0, 12, 0}, {0, 0, 3}, {-1, 0, 0}, 30);
  AddPatch(s, {3, 6, 0}, {12, 0, 0}, {0, 0, 3}, {0, -1, 0}, 30);
  return s;
}

const Pose3 kTbaseScanner = MakePose(0.2, 0.0, 1.2, 0.0, DegToRad(20.0), 0.0);

// A registration that ended at T_map_scanner = correction × odometry, with its last iterations
// approaching it by `step_m` per iteration (0: settled), at the 60-iteration cap.
LocalizationResult Registration(const Pose3& T_map_base_prior, const Pose3& correction,
                                const Surface& surface, double step_m = 0.0) {
  LocalizationResult r;
  r.T_map_scanner_odometry = T_map_base_prior * kTbaseScanner;
  r.T_map_scanner = correction * r.T_map_scanner_odometry;
  registration::IcpResult& icp = r.icp;
  icp.T_target_source = r.T_map_scanner;
  icp.converged = false;
  icp.termination = registration::IcpTermination::kIterationCap;
  icp.iterations = 60;
  for (int k = 0; k < 60; ++k) {
    Pose3 T = r.T_map_scanner;
    T.translation().x() += step_m * (59 - k);
    icp.pose_history.push_back(T);
    icp.mse_history_m2.push_back(4.8e-4 * (1.0 + 0.004 * (k % 3)));
    icp.step_cost_change.push_back(0.002 * (k % 3));
  }
  icp.matches = 25000;
  icp.inliers = 17000;
  icp.inlier_ratio = 0.68;
  icp.rms_m = 0.022;
  icp.health = registration::ComputeHealth(surface.points, surface.normals);
  return r;
}

FixPrior Prior() {
  FixPrior p;
  p.T_map_base = MakePose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  p.covariance = Matrix6d::Zero();
  p.covariance.diagonal() << 0.04, 0.09, 0.01, 1e-5, 2e-5, 4e-4;
  return p;
}

const FixCheck& Check(const FixVerdict& v, const std::string& name) {
  for (const FixCheck& c : v.checks) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no check " << name;
  return v.checks.front();
}

double Dist(const Pose3& a, const Pose3& b) { return (a.translation() - b.translation()).norm(); }
double Angle(const Pose3& a, const Pose3& b) {
  return RotationAngleBetween(a.linear(), b.linear());
}

// The outside client's case: the cap reached, the fit excellent (RMS 0.022 m, 68 % inliers, the
// last iterations settled): applied, the correction as registered.
TEST(FixGate, GoodFitAtTheIterationCapIsApplied) {
  const FixPrior prior = Prior();
  const Pose3 correction = MakePose(0.05, -0.06, 0.01, 0.0, 0.0, DegToRad(0.3));
  const FixVerdict v =
      EvaluateFix(Registration(prior.T_map_base, correction, Corner()), prior, 0.0);
  EXPECT_TRUE(v.accepted) << v.summary;
  EXPECT_EQ(v.refusal, FixRefusal::kNone);
  EXPECT_TRUE(v.converged);
  EXPECT_EQ(v.iterations, 60);
  EXPECT_EQ(v.window, 5);
  EXPECT_EQ(v.constrained_directions, 6) << v.eigenvalues.transpose();
  EXPECT_TRUE(v.free_axes.empty());
  // Nothing is free: the fix is the registration itself.
  EXPECT_LT(Dist(v.T_map_base, correction * prior.T_map_base), 1e-9);
  EXPECT_LT(Angle(v.T_map_base, correction * prior.T_map_base), 1e-9);
  EXPECT_LT(Dist(v.T_map_scanner, v.T_map_scanner_registered), 1e-9);
  EXPECT_EQ(v.summary.rfind("ok: ", 0), 0u) << v.summary;
  for (const FixCheck& c : v.checks) EXPECT_TRUE(c.passed) << c.name;
  // Constrained everywhere: the fix's covariance is the fix's, whatever the prior's.
  EXPECT_NEAR(v.position_sigma_m, FixGateConfig{}.fix_position_sigma_m, 1e-9);
}

// Every threshold is named by its config field, in the order judged.
TEST(FixGate, EveryThresholdIsNamedInTheVerdict) {
  const FixPrior prior = Prior();
  const FixVerdict v =
      EvaluateFix(Registration(prior.T_map_base, Pose3::Identity(), Corner()), prior, 0.0);
  std::vector<std::string> names;
  for (const FixCheck& c : v.checks) names.push_back(c.name);
  const std::vector<std::string> expected = {
      "converged_translation_m", "converged_rotation_rad",
      "converged_cost_change",   "max_rms_m",
      "min_inlier_ratio",        "min_constrained_directions",
      "max_correction_m",        "max_correction_yaw_rad",
      "gate_position_m",         "gate_yaw_rad"};
  EXPECT_EQ(names, expected);
  const FixGateConfig config;
  EXPECT_EQ(Check(v, "max_rms_m").limit, config.max_rms_m);
  EXPECT_EQ(Check(v, "max_rms_m").value, 0.022);
  EXPECT_EQ(Check(v, "min_inlier_ratio").kind, FixCheck::Kind::kAtLeast);
}

TEST(FixGate, FitStillMovingIsRefusedAsNotConverged) {
  const FixPrior prior = Prior();
  // 3 mm per iteration: the last five iterations span 12 mm > 5 mm.
  const FixVerdict v =
      EvaluateFix(Registration(prior.T_map_base, Pose3::Identity(), Corner(), 0.003), prior, 0.0);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.refusal, FixRefusal::kNotConverged);
  EXPECT_FALSE(v.converged);
  EXPECT_NEAR(v.window_translation_m, 0.012, 1e-9);
  EXPECT_EQ(v.reason, "converged_translation_m: 0.012 m > 0.005 m") << v.reason;
  EXPECT_EQ(v.summary.rfind("refused: converged_translation_m", 0), 0u) << v.summary;
}

TEST(FixGate, CostStillFallingIsRefusedAsNotConverged) {
  const FixPrior prior = Prior();
  LocalizationResult r = Registration(prior.T_map_base, Pose3::Identity(), Corner());
  // The fourth-last step still lowered its pairs' cost by 12 %; one before the window by 40 %.
  r.icp.step_cost_change[54] = 0.40;
  r.icp.step_cost_change[56] = 0.12;
  FixVerdict v = EvaluateFix(r, prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kNotConverged);
  EXPECT_NEAR(v.window_cost_change, 0.12, 1e-12);
  EXPECT_EQ(v.reason, "converged_cost_change: 0.120 > 0.050");
  r.icp.step_cost_change[56] = 0.0;
  v = EvaluateFix(r, prior, 0.0);
  EXPECT_TRUE(v.accepted) << v.summary;  // the 40 % step is outside the window
}

TEST(FixGate, TooFewMatchesIsNotConverged) {
  const FixPrior prior = Prior();
  LocalizationResult r = Registration(prior.T_map_base, Pose3::Identity(), Corner());
  r.icp.termination = registration::IcpTermination::kTooFewMatches;
  r.icp.inliers = 4;
  const FixVerdict v = EvaluateFix(r, prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kNotConverged);
  EXPECT_EQ(v.reason, "too few matches (4 inliers)");
}

TEST(FixGate, BadFitIsRefusedWithTheFirstFailedThreshold) {
  const FixPrior prior = Prior();
  LocalizationResult r = Registration(prior.T_map_base, Pose3::Identity(), Corner());
  r.icp.rms_m = 0.31;
  FixVerdict v = EvaluateFix(r, prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kRmsTooHigh);
  EXPECT_EQ(v.reason, "max_rms_m: 0.310 m > 0.250 m");
  EXPECT_FALSE(Check(v, "max_rms_m").passed);
  r.icp.rms_m = 0.022;
  r.icp.inlier_ratio = 0.21;
  v = EvaluateFix(r, prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kTooFewInliers);
  EXPECT_EQ(v.reason, "min_inlier_ratio: 0.210 < 0.300");
  // Both bad: the first judged is named, both are failed in the list.
  r.icp.rms_m = 0.31;
  v = EvaluateFix(r, prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kRmsTooHigh);
  EXPECT_FALSE(Check(v, "min_inlier_ratio").passed);
}

TEST(FixGate, NoMatchedGeometryIsUnconstrained) {
  const FixPrior prior = Prior();
  LocalizationResult r = Registration(prior.T_map_base, Pose3::Identity(), Corner());
  r.icp.health = registration::ComputeHealth({}, {});
  const FixVerdict v = EvaluateFix(r, prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kUnconstrained);
  EXPECT_EQ(v.reason, "min_constrained_directions: 0 < 1");
  EXPECT_EQ(v.free_axes.size(), 6u);
}

// The innovation gate grows with the distance driven: 0.5 m + 0.05 × d.
TEST(FixGate, InnovationGateGrowsWithTheDistanceDriven) {
  const FixPrior prior = Prior();
  const Pose3 correction = MakePose(0.9, 0.0, 0.0, 0.0, 0.0, 0.0);
  const LocalizationResult r = Registration(prior.T_map_base, correction, Corner());
  FixVerdict v = EvaluateFix(r, prior, 5.0);
  EXPECT_EQ(v.refusal, FixRefusal::kInconsistentPosition);
  EXPECT_EQ(v.reason, "gate_position_m: 0.900 m > 0.750 m after 5.0 m driven") << v.reason;
  EXPECT_NEAR(Check(v, "gate_position_m").limit, 0.75, 1e-12);
  v = EvaluateFix(r, prior, 10.0);
  EXPECT_TRUE(v.accepted) << v.summary;
}

TEST(FixGate, LargeCorrectionsAreRefused) {
  const FixPrior prior = Prior();
  FixVerdict v = EvaluateFix(Registration(prior.T_map_base, MakePose(5.5, 0, 0, 0, 0, 0), Corner()),
                             prior, 500.0);
  EXPECT_EQ(v.refusal, FixRefusal::kCorrectionTooLarge);
  EXPECT_EQ(v.reason, "max_correction_m: 5.500 m > 5.000 m");
  v = EvaluateFix(Registration(prior.T_map_base, MakePose(0, 0, 0, 0, 0, DegToRad(3.0)), Corner()),
                  prior, 0.0);
  EXPECT_EQ(v.refusal, FixRefusal::kInconsistentYaw);
  EXPECT_EQ(v.reason, "gate_yaw_rad: 3.00 deg > 2.00 deg");
}

// A plane constrains z, roll and pitch only: x, y and yaw keep the prior's values and its
// covariance; z, roll and pitch take the registration's, with the fix's sigmas.
TEST(FixGate, PlaneKeepsTheOdometryInXYAndYaw) {
  const FixPrior prior = Prior();
  const Pose3 correction = MakePose(0.3, 0.2, 0.05, DegToRad(0.3), DegToRad(-0.2), DegToRad(2.0));
  const FixVerdict v = EvaluateFix(Registration(prior.T_map_base, correction, Plane()), prior, 0.0);
  EXPECT_TRUE(v.accepted) << v.summary;
  EXPECT_EQ(v.constrained_directions, 3) << v.eigenvalues.transpose();
  EXPECT_EQ(v.free_axes, (std::vector<std::string>{"x", "y", "yaw"}));
  // e = (δp, ω) of the correction about the base (at the origin): the fix keeps (0, 0, δp_z,
  // ω_x, ω_y, 0).
  const Eigen::Vector3d w = QuaternionLog(Eigen::Quaterniond(correction.linear()));
  const Eigen::Matrix3d R = QuaternionExp(Eigen::Vector3d(w.x(), w.y(), 0.0)).toRotationMatrix();
  EXPECT_NEAR(v.T_map_base.translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(v.T_map_base.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(v.T_map_base.translation().z(), correction.translation().z(), 1e-12);
  EXPECT_LT(RotationAngleBetween(v.T_map_base.linear(), R), 1e-12);
  // Covariance: x, y and yaw as the prior's, z, roll and pitch the fix's.
  const FixGateConfig c;
  Eigen::Matrix<double, 6, 1> expected;
  expected << 0.04, 0.09, c.fix_position_sigma_m * c.fix_position_sigma_m,
      c.fix_rotation_sigma_rad * c.fix_rotation_sigma_rad,
      c.fix_rotation_sigma_rad * c.fix_rotation_sigma_rad, 4e-4;
  EXPECT_LT((v.covariance.diagonal() - expected).cwiseAbs().maxCoeff(), 1e-12)
      << v.covariance.diagonal().transpose();
  EXPECT_NEAR(v.position_sigma_m, 0.3, 1e-9);  // the prior's y
  EXPECT_NEAR(v.yaw_sigma_rad, 0.02, 1e-6);    // about map z, the base tilted by the fix
  EXPECT_EQ(v.free_directions.size(), 3u);
  // The fix's error model: the kept part of the prior plus the constrained part of the fix.
  EXPECT_LT((v.keep.diagonal() - (Eigen::Matrix<double, 6, 1>() << 1, 1, 0, 0, 0, 1).finished())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

// A trench along x constrains everything but the translation along its axis.
TEST(FixGate, TrenchKeepsTheOdometryAlongItsAxis) {
  const FixPrior prior = Prior();
  const Pose3 correction = MakePose(0.4, 0.15, 0.03, 0.0, 0.0, DegToRad(1.0));
  const FixVerdict v =
      EvaluateFix(Registration(prior.T_map_base, correction, TrenchAlongX()), prior, 0.0);
  EXPECT_TRUE(v.accepted) << v.summary;
  EXPECT_EQ(v.constrained_directions, 5) << v.eigenvalues.transpose();
  EXPECT_EQ(v.free_axes, (std::vector<std::string>{"x"}));
  ASSERT_EQ(v.free_directions.size(), 1u);
  EXPECT_GT(std::abs(v.free_directions[0].x()), 1.0 - 1e-9) << v.free_directions[0].transpose();
  // The base keeps the prior's x; y, z and the attitude are the registration's.
  const Pose3 registered_base = correction * prior.T_map_base;
  EXPECT_NEAR(v.T_map_base.translation().x(), prior.T_map_base.translation().x(), 1e-12);
  EXPECT_NEAR(v.T_map_base.translation().y(), registered_base.translation().y(), 1e-12);
  EXPECT_NEAR(v.T_map_base.translation().z(), registered_base.translation().z(), 1e-12);
  EXPECT_LT(Angle(v.T_map_base, registered_base), 1e-12);
  EXPECT_NEAR(v.covariance(0, 0), 0.04, 1e-12);  // the prior's x variance
  EXPECT_NEAR(v.position_sigma_m, 0.2, 1e-9);
}

TEST(FixGate, ConfigNamesTheBadField) {
  FixGateConfig c;
  c.max_rms_m = -1.0;
  ASSERT_FALSE(c.Validate().ok());
  EXPECT_NE(c.Validate().error().message.find("FixGateConfig.max_rms_m"), std::string::npos);
  c = {};
  c.min_inlier_ratio = 1.5;
  EXPECT_NE(c.Validate().error().message.find("min_inlier_ratio"), std::string::npos);
  c = {};
  c.convergence_window = 0;
  EXPECT_NE(c.Validate().error().message.find("convergence_window"), std::string::npos);
  EXPECT_TRUE(FixGateConfig{}.Validate().ok());
}

TEST(HealthPolicy, StaleOrUncertainLocalisationBlocksApproval) {
  const HealthPolicyConfig policy;  // 35 m, 0.5 m, 3 deg
  LocalizationHealth h = JudgeLocalizationHealth(12.0, 0.05, DegToRad(0.5), {}, policy);
  EXPECT_TRUE(h.ok);
  EXPECT_TRUE(h.reason.empty());
  h = JudgeLocalizationHealth(41.25, 0.05, DegToRad(0.5), {}, policy);
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.reason, "localisation is 41.2 m old (max_distance_since_fix_m 35.0 m)");
  h = JudgeLocalizationHealth(1.0, 0.62, DegToRad(0.5), {"x", "y", "yaw"}, policy);
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.reason,
            "the last fix's weakest direction has sigma 0.620 m (max_position_sigma_m 0.500 m)");
  EXPECT_EQ(h.free_axes.size(), 3u);
  h = JudgeLocalizationHealth(1.0, 0.1, DegToRad(3.5), {}, policy);
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.reason, "the last fix's yaw sigma is 3.50 deg (max_yaw_sigma_rad 3.00 deg)");
  HealthPolicyConfig bad;
  bad.max_distance_since_fix_m = 0.0;
  EXPECT_NE(bad.Validate().error().message.find("max_distance_since_fix_m"), std::string::npos);
}

}  // namespace
}  // namespace terramesh::localization
