// Robot files (docs/robots/README.md): every key parsed, every error naming the key, a round trip
// through ToYaml, and the simulated rover's file equal to the defaults.
#include <gtest/gtest.h>

#include <fstream>

#include "common/core/pose.hpp"
#include "common/estimation/robot_config.hpp"

namespace terramesh::estimation {
namespace {

const std::filesystem::path kSource = TERRAMESH_SOURCE_DIR;

TEST(RobotConfig, TheSimulatedRoversFileIsItsConfig) {
  auto sim = LoadRobotFile(kSource / "docs/robots/sim.yaml");
  ASSERT_TRUE(sim.ok()) << sim.error().ToString();
  EXPECT_TRUE(*sim == SimulatedRoverConfig()) << ToYaml(*sim);
  // Only the estimator's disturbance mode and zero-rate updates differ from a bare file's.
  RobotConfig bare;
  EXPECT_EQ(bare.estimator.disturbance, DisturbanceMode::kDetect);
  EXPECT_TRUE(bare.estimator.zero_rate_updates);
  bare.estimator.disturbance = DisturbanceMode::kIntegrate;
  bare.estimator.zero_rate_updates = false;
  EXPECT_TRUE(bare == *sim);
}

TEST(RobotConfig, EveryRobotFileInDocsIsValid) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kSource / "docs/robots")) {
    if (e.path().extension() != ".yaml") continue;
    auto r = LoadRobotFile(e.path());
    EXPECT_TRUE(r.ok()) << e.path() << ": " << r.error().ToString();
    ++n;
  }
  EXPECT_GE(n, 2);
}

TEST(RobotConfig, RoundTripsBitForBit) {
  RobotConfig c;
  c.name = "test";
  c.topics["imu"] = "/imu";
  c.topics["gps"] = "/fix";
  c.imu.mounting.q_base_sensor =
      Eigen::Quaterniond(RotationFromRollPitchYaw(0.1, -0.2, 1.3)).normalized();
  c.imu.mounting.t_base_sensor_m = Eigen::Vector3d(0.1, 1.0 / 3.0, -0.25);
  c.imu.gyro.noise_density = 1.0 / 7.0;
  c.imu.vibration_accel_sigma_mps2 = 0.3;
  c.wheels.source = WheelSource::kTwist;
  c.wheels.slip.skid_factor = 1.7;
  c.heading.source = HeadingSource::kImuOrientation;
  c.heading.sigma_rad = 0.05;
  c.heading.policy = CompassPolicy::kAlways;
  c.gps.fuse = true;
  c.gps.antenna.t_base_sensor_m = Eigen::Vector3d(0, 0, 1);
  c.estimator.initial_attitude = InitialAttitude::kGiven;
  c.estimator.initial_rpy_rad = Eigen::Vector3d(0.01, 0.02, 0.03);
  c.estimator.disturbance = DisturbanceMode::kDetect;
  c.estimator.zero_rate_updates = true;
  ASSERT_TRUE(c.Validate().ok()) << c.Validate().error().ToString();
  auto back = ParseRobotYaml(ToYaml(c), "round trip");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_TRUE(*back == c) << ToYaml(*back);
}

TEST(RobotConfig, AnglesInDegreesAndEulerMountings) {
  auto r = ParseRobotYaml(R"(
name: rotated
imu:
  mounting: {rotation_rpy_deg: [90, 0, 90], translation_m: [0.5, 0, 0]}
heading: {source: imu_orientation, sigma_deg: 2}
estimator: {initial_rpy_deg: [0, 0, 45]}
)",
                          "inline");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const Eigen::Matrix3d R = r->imu.mounting.q_base_sensor.toRotationMatrix();
  EXPECT_TRUE(R.isApprox(RotationFromRollPitchYaw(kPi / 2, 0, kPi / 2), 1e-12));
  EXPECT_DOUBLE_EQ(r->heading.sigma_rad, DegToRad(2.0));
  EXPECT_DOUBLE_EQ(r->estimator.initial_rpy_rad.z(), DegToRad(45.0));
}

TEST(RobotConfig, ErrorsNameTheFileAndTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"imu: {gyro: {noise_densty: 1}}", "f.yaml.imu.gyro.noise_densty: unknown key"},
      {"imu: {rate_hz: fast}", "f.yaml.imu.rate_hz: expected a number, got 'fast'"},
      {"imu: {rate_hz: -3}", "f.yaml.imu.rate_hz: -3 must be > 0"},
      {"heading: {source: sun}",
       "f.yaml.heading.source: 'sun' (expected none, compass, "
       "imu_orientation)"},
      {"imu: {mounting: {rotation_wxyz: [1, 1, 0, 0]}}", "not a unit quaternion"},
      {"imu: {mounting: {translation_m: [1, 2]}}", "expected a list of 3 numbers"},
      {"topics: {imu: imu}", "topics.imu: 'imu' is not a topic name"},
      {"topics: {lidar: /x}", "f.yaml.topics.lidar: unknown key"},
      {"estimator: {disturbance: maybe}", "estimator.disturbance: 'maybe'"},
      {"[1, 2", "f.yaml: not YAML"},
  };
  for (const auto& [text, want] : cases) {
    auto r = ParseRobotYaml(text, "f.yaml");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().message.find(want), std::string::npos)
        << text << " -> " << r.error().message;
  }
  auto missing = LoadRobotFile("/nonexistent/robot.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

TEST(RobotConfig, TopicOverrides) {
  RobotConfig c;
  ASSERT_TRUE(ApplyTopicOverride("imu=/imu/raw", c).ok());
  EXPECT_EQ(c.topics["imu"], "/imu/raw");
  EXPECT_FALSE(ApplyTopicOverride("imu", c).ok());
  EXPECT_NE(ApplyTopicOverride("camera=/c", c).error().message.find("unknown role 'camera'"),
            std::string::npos);
  EXPECT_FALSE(ApplyTopicOverride("imu=raw", c).ok());
}

TEST(RobotConfig, TheOdometryConfigFollowsTheFile) {
  RobotConfig c;
  c.imu.gyro.noise_density = 2e-3;
  c.imu.accel.noise_density = 0.02;
  c.imu.vibration_accel_sigma_mps2 = 0.4;
  c.estimator.disturbance = DisturbanceMode::kDetect;
  c.estimator.zero_rate_updates = true;
  const Odometry3DConfig o = OdometryConfigFor(c);
  EXPECT_DOUBLE_EQ(o.filter.gyro_noise_density, 2e-3);
  EXPECT_DOUBLE_EQ(o.disturbance_accel_noise_density, 0.02);
  EXPECT_DOUBLE_EQ(o.vibration_accel_sigma_mps2, 0.4);
  EXPECT_DOUBLE_EQ(o.filter.vibration_accel_sigma_mps2, 0.4);
  EXPECT_FALSE(o.integrate_disturbances);
  EXPECT_TRUE(o.detect_disturbances);
  EXPECT_TRUE(o.zero_rate_updates);
}

}  // namespace
}  // namespace terramesh::estimation
