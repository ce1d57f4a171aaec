// rover_server's configuration: YAML keys, types and ranges named in errors; flags syntax;
// --print-config output reads back as the same configuration.
#include "rover_server/config.hpp"

#include "common/core/pose.hpp"
#include "common/estimation/track_estimator.hpp"
#include "common/sim/ground.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "rover_server/drivers/sim_body.hpp"
#include "rover_server/sim_rover.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/test_data.hpp"

namespace terramesh::rover {
namespace {

TEST(ConfigTest, YamlOverridesDefaultsAndRoundTripsThroughToYaml) {
  RoverServerConfig c;
  ASSERT_TRUE(LoadConfigText("listen: 127.0.0.1:6000\nworld:\n  seed: 42\n  size_m: 60\n"
                             "start_pose:\n  x_m: 10.5\n  yaw_deg: -30\n"
                             "lidar:\n  azimuth_step_deg: 0.16\n",
                             "t.yaml", c)
                  .ok());
  EXPECT_EQ(c.listen, "127.0.0.1:6000");
  EXPECT_EQ(c.world_seed, 42u);
  EXPECT_EQ(c.world_size_m, 60.0);
  EXPECT_EQ(c.start_x_m, 10.5);
  EXPECT_EQ(c.start_y_m, 20.0);  // default kept
  EXPECT_EQ(c.start_yaw_deg, -30.0);
  EXPECT_EQ(c.lidar_azimuth_step_deg, 0.16);
  EXPECT_EQ(c.lidar_elevation_step_deg, 0.26);
  EXPECT_TRUE(c.Validate().ok());

  RoverServerConfig back;
  ASSERT_TRUE(LoadConfigText(ToYaml(c), "printed", back).ok()) << ToYaml(c);
  EXPECT_EQ(back.listen, c.listen);
  EXPECT_EQ(back.world_seed, c.world_seed);
  EXPECT_EQ(back.world_size_m, c.world_size_m);
  EXPECT_EQ(back.start_x_m, c.start_x_m);
  EXPECT_EQ(back.start_yaw_deg, c.start_yaw_deg);
  EXPECT_EQ(back.lidar_azimuth_step_deg, c.lidar_azimuth_step_deg);
  EXPECT_EQ(back.lidar_range_noise_sigma_m, c.lidar_range_noise_sigma_m);
}

TEST(ConfigTest, ErrorsNameTheFileAndTheKey) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"world:\n  seed: -3\n", "t.yaml: world.seed: expected a non-negative integer, got '-3'"},
      {"lidar:\n  max_range_m: far\n", "t.yaml: lidar.max_range_m: expected a number, got 'far'"},
      {"sim: maybe\n", "t.yaml: sim: expected true or false, got 'maybe'"},
      {"speed: 3\n", "t.yaml: speed: unknown key"},
      {"start_pose:\n  z_m: 1\n", "t.yaml: start_pose.z_m: unknown key"},
      {"world: [1, 2]\n", "t.yaml: world.: expected a mapping"},
      {"world:\n  seed: 1\n bad indent\n", "t.yaml: line"},
  };
  for (const Case& c : cases) {
    RoverServerConfig config;
    const Status s = LoadConfigText(c.yaml, "t.yaml", config);
    ASSERT_FALSE(s.ok()) << c.yaml;
    EXPECT_NE(s.error().message.find(c.expected), std::string::npos)
        << "got: " << s.error().message << "\nexpected: " << c.expected;
  }
}

TEST(ConfigTest, ValidateNamesTheBadField) {
  RoverServerConfig c;
  c.start_y_m = 130.0;
  EXPECT_NE(c.Validate().error().message.find("start_pose.y_m"), std::string::npos);
  c = {};
  c.lidar_elevation_step_deg = 0.0;
  EXPECT_NE(c.Validate().error().message.find("lidar.elevation_step_deg"), std::string::npos);
  c = {};
  c.listen = "nowhere";
  EXPECT_NE(c.Validate().error().message.find("listen"), std::string::npos);
  c = {};
  c.sim = false;
  EXPECT_NE(c.Validate().error().message.find("sim: false"), std::string::npos);
}

TEST(ConfigTest, AReplayArchiveReadsValidatesAndPrintsBack) {
  RoverServerConfig c;
  ASSERT_TRUE(LoadConfigText("replay:\n  archive: run.db\n  mission: 3\n", "t.yaml", c).ok());
  EXPECT_EQ(c.replay_archive, "run.db");
  EXPECT_EQ(c.replay_mission, 3);
  EXPECT_TRUE(c.Validate().ok());
  RoverServerConfig back;
  ASSERT_TRUE(LoadConfigText(ToYaml(c), "printed", back).ok()) << ToYaml(c);
  EXPECT_EQ(back.replay_archive, "run.db");
  EXPECT_EQ(back.replay_mission, 3);
  EXPECT_NE(LoadConfigText("replay:\n  file: x\n", "t.yaml", c)
                .error()
                .message.find("t.yaml: replay.file: unknown key"),
            std::string::npos);
  c.scans_dir = "scans";
  EXPECT_NE(c.Validate().error().message.find("both replace the LIDAR"), std::string::npos);
  c = {};
  c.replay_mission = 2;
  EXPECT_NE(c.Validate().error().message.find("replay.mission: 2 without replay.archive"),
            std::string::npos);
  c.replay_archive = "run.db";
  c.replay_mission = -1;
  EXPECT_NE(c.Validate().error().message.find("replay.mission: -1"), std::string::npos);
}

TEST(ConfigTest, RoverSectionsReadValidateAndPrintBack) {
  RoverServerConfig c;
  ASSERT_TRUE(LoadConfigText("time:\n  clock: wall\n  scale: 40\n  control_rate_hz: 50\n"
                             "link:\n  timeout_s: 2\n"
                             "lease:\n  timeout_s: 3\nprior:\n  cell_m: 1\n"
                             "localization:\n  target: scans\n  method: icp7\n"
                             "imu:\n  preset: dmars\n  device: /dev/ttyS9\n  baud: 9600\n"
                             "sim_faults:\n  imu_silent_after_m: 4\n",
                             "t.yaml", c)
                  .ok());
  EXPECT_EQ(c.clock, "wall");
  EXPECT_EQ(c.time_scale, 40.0);
  EXPECT_EQ(c.control_rate_hz, 50.0);
  EXPECT_EQ(c.link_timeout_s, 2.0);
  EXPECT_EQ(c.lease_timeout_s, 3.0);
  EXPECT_EQ(c.prior_cell_m, 1.0);
  EXPECT_EQ(c.localization_target, "scans");
  EXPECT_EQ(c.localization_method, "icp7");
  EXPECT_EQ(c.imu_preset, "dmars");
  EXPECT_EQ(c.imu_device, "/dev/ttyS9");
  EXPECT_EQ(c.imu_baud, 9600u);
  EXPECT_EQ(c.fault_imu_silent_after_m, 4.0);
  EXPECT_TRUE(c.Validate().ok());
  RoverServerConfig back;
  ASSERT_TRUE(LoadConfigText(ToYaml(c), "printed", back).ok()) << ToYaml(c);
  EXPECT_EQ(back.clock, "wall");
  EXPECT_EQ(back.time_scale, 40.0);
  EXPECT_EQ(back.localization_target, "scans");
  EXPECT_EQ(back.imu_device, "/dev/ttyS9");
  EXPECT_EQ(back.fault_imu_silent_after_m, 4.0);
  const std::pair<const char*, const char*> bad[] = {
      {"time:\n  clock: wall\n  scale: 0\n", "time.scale"},
      {"time:\n  clock: wall\n  scale: 5000\n", "time.scale"},
      {"time:\n  clock: sundial\n", "time.clock: 'sundial' (expected lockstep or wall)"},
      {"time:\n  scale: 20\n", "set time.clock: wall with it"},
      {"imu:\n  device: /dev/ttyS9\n", "imu.device: '/dev/ttyS9' is a real device"},
      {"lockstep:\n  mesh_s: -1\n", "lockstep.mesh_s"},
      {"link:\n  timeout_s: -1\n", "link.timeout_s"},
      {"localization:\n  target: stars\n", "localization.target: 'stars'"},
      {"localization:\n  method: magic\n", "localization.method: 'magic'"},
      {"sim_faults:\n  imu_silent_after_m: -2\n", "sim_faults.imu_silent_after_m"},
      {"prior:\n  cell_m: 60\n", "prior.cell_m"},
      {"lease:\n  timeout: 3\n", "lease.timeout: unknown key"}};
  for (const auto& [yaml, expected] : bad) {
    RoverServerConfig d;
    Status s = LoadConfigText(yaml, "t.yaml", d);
    if (s.ok()) s = d.Validate();
    ASSERT_FALSE(s.ok()) << yaml;
    EXPECT_NE(s.error().message.find(expected), std::string::npos) << s.error().message;
  }
}

TEST(ConfigTest, EveryNumberIsRangeCheckedAndCombinationsBounded) {
  // Each value would have made the rover abort, never finish or overflow.
  const std::pair<const char*, const char*> bad[] = {
      {"prior:\n  cell_m: 1e-6\n", "prior.cell_m: 1e-06 (expected 0.05 to 10)"},
      {"time:\n  control_rate_hz: 1e-9\n", "time.control_rate_hz: 1e-09 (expected 1 to 1000)"},
      {"lease:\n  timeout_s: 1e308\n", "lease.timeout_s: 1e+308 (expected 0.5 to 3600)"},
      {"world:\n  cell_m: 0.01\n", "world.cell_m: 0.01 (expected 0.05 to 10)"},
      {"world:\n  size_m: 2000\n  cell_m: 0.05\n", "(at most 4096 x 4096)"},
      {"lidar:\n  azimuth_step_deg: 0.01\n  elevation_step_deg: 0.01\n",
       "16000000 beams per scan (at most 4,000,000)"},
      {"limits:\n  max_telemetry_streams: 100000\n", "limits.max_telemetry_streams"},
      {"limits:\n  store_max_mb: 1\n", "limits.store_max_mb"},
      {"listen: 127.0.0.1:99999\n", "port '99999'"},
      {"listen: 0.0.0.0:50051\n", "not a loopback address"},
      {"time:\n  scale: 2\ntime:\n  scale: 3\n", "time: given twice (line 3)"},
      {"lease:\n  timeout_s: 3\n  timeout_s: 4\n", "lease.timeout_s: given twice"},
      {"security:\n  insecure_role: admin\n", "security.insecure_role"},
      {"security:\n  tls_dir: /nonexistent\n", "tls.ca_file"},
  };
  for (const auto& [yaml, expected] : bad) {
    RoverServerConfig d;
    Status s = LoadConfigText(yaml, "t.yaml", d);
    if (s.ok()) s = d.Validate();
    ASSERT_FALSE(s.ok()) << yaml;
    EXPECT_NE(s.error().message.find(expected), std::string::npos)
        << yaml << "got: " << s.error().message << "\nexpected: " << expected;
  }
  // --insecure allows every interface; the limits and the security section read back.
  RoverServerConfig c;
  ASSERT_TRUE(LoadConfigText("listen: 0.0.0.0:50051\nsecurity:\n  insecure: true\n"
                             "  insecure_role: observer\nlimits:\n  max_plan_segments: 50\n",
                             "t.yaml", c)
                  .ok());
  EXPECT_TRUE(c.Validate().ok()) << c.Validate().error().message;
  EXPECT_EQ(c.security.insecure_role, api::Role::kObserver);
  EXPECT_EQ(c.max_plan_segments, 50u);
  RoverServerConfig back;
  ASSERT_TRUE(LoadConfigText(ToYaml(c), "printed", back).ok()) << ToYaml(c);
  EXPECT_TRUE(back.security.insecure);
  EXPECT_EQ(back.security.insecure_role, api::Role::kObserver);
  EXPECT_EQ(back.max_plan_segments, 50u);
}

// The fix gate's and the health policy's thresholds: read by their field names, validated naming
// the key, printed back.
TEST(ConfigTest, FixGateAndHealthPolicySections) {
  RoverServerConfig c;
  ASSERT_TRUE(LoadConfigText("fix_gate:\n  max_rms_m: 0.2\n  convergence_window: 7\n"
                             "  min_constraint_eigenvalue: 0.001\n"
                             "health_policy:\n  max_distance_since_fix_m: 12\n",
                             "t.yaml", c)
                  .ok());
  EXPECT_EQ(c.fix_gate.max_rms_m, 0.2);
  EXPECT_EQ(c.fix_gate.convergence_window, 7);
  EXPECT_EQ(c.fix_gate.min_constraint_eigenvalue, 0.001);
  EXPECT_EQ(c.fix_gate.min_inlier_ratio, 0.3);  // default kept
  EXPECT_EQ(c.health_policy.max_distance_since_fix_m, 12.0);
  EXPECT_TRUE(c.Validate().ok());
  RoverServerConfig back;
  ASSERT_TRUE(LoadConfigText(ToYaml(c), "printed", back).ok()) << ToYaml(c);
  EXPECT_EQ(back.fix_gate.max_rms_m, 0.2);
  EXPECT_EQ(back.fix_gate.convergence_window, 7);
  EXPECT_DOUBLE_EQ(back.fix_gate.gate_yaw_rad, c.fix_gate.gate_yaw_rad);  // 15 digits
  EXPECT_EQ(back.health_policy.max_distance_since_fix_m, 12.0);
  EXPECT_DOUBLE_EQ(back.health_policy.max_yaw_sigma_rad, c.health_policy.max_yaw_sigma_rad);

  RoverServerConfig bad;
  ASSERT_TRUE(LoadConfigText("fix_gate:\n  max_rms_m: -1\n", "t.yaml", bad).ok());
  ASSERT_FALSE(bad.Validate().ok());
  EXPECT_EQ(bad.Validate().error().message.rfind("fix_gate.max_rms_m: ", 0), 0u)
      << bad.Validate().error().message;
  bad = {};
  ASSERT_TRUE(LoadConfigText("health_policy:\n  max_position_sigma_m: 0\n", "t.yaml", bad).ok());
  EXPECT_EQ(bad.Validate().error().message.rfind("health_policy.max_position_sigma_m: ", 0), 0u)
      << bad.Validate().error().message;
  const Status unknown = LoadConfigText("fix_gate:\n  max_rmse: 1\n", "t.yaml", bad);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("fix_gate.max_rmse: unknown key"), std::string::npos);
}

// --world FILE: a DEM raster (an ESRI ASCII grid read through GDAL) becomes the world the rover
// drives on; a raster with no-data cells is refused, naming them.
TEST(ConfigTest, AWorldFromADemFile) {
  const auto dir = test::TempDir("world_dem");
  const std::string path = (dir / "hill.asc").string();
  {
    std::ofstream out(path);
    out << "ncols 60\nnrows 50\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n";
    for (int r = 0; r < 50; ++r) {
      for (int c = 0; c < 60; ++c) out << 0.02 * c + 0.01 * r << (c + 1 < 60 ? " " : "\n");
    }
  }
  RoverServerConfig config;
  config.world_file = path;
  config.start_x_m = 30.0;
  config.start_y_m = 20.0;
  auto sim = BuildSimulatedRover(config);
  ASSERT_TRUE(sim.ok()) << sim.error().ToString();
  EXPECT_EQ((*sim)->world->ground.cols, 60);
  EXPECT_EQ((*sim)->world->ground.rows, 50);
  const Pose3 T = (*sim)->rover->T_map_base();
  EXPECT_NEAR(T.translation().x(), 30.0, 1e-9);
  EXPECT_NEAR(T.translation().z(), *(*sim)->world->GroundHeight(30.0, 20.0), 0.05);
  auto map = (*sim)->rover->Map();
  ASSERT_TRUE(map.ok());
  EXPECT_GT(map->prior_faces, 1000);
  {
    std::ofstream out(path);
    out << "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n"
        << "1 2 3\n4 -9999 6\n7 8 9\n";
  }
  config.start_x_m = 1.0;
  config.start_y_m = 1.0;
  auto holed = BuildSimulatedRover(config);
  ASSERT_FALSE(holed.ok());
  EXPECT_NE(holed.error().message.find("without data"), std::string::npos) << holed.error().message;
}

TEST(ConfigTest, StartPoseFlag) {
  RoverServerConfig c;
  ASSERT_TRUE(ParseStartPose("12.5,-3,90", c).ok());
  EXPECT_EQ(c.start_x_m, 12.5);
  EXPECT_EQ(c.start_y_m, -3.0);
  EXPECT_EQ(c.start_yaw_deg, 90.0);
  EXPECT_FALSE(ParseStartPose("1,2", c).ok());
  EXPECT_FALSE(ParseStartPose("1,2,3,4", c).ok());
  EXPECT_FALSE(ParseStartPose("1,2,x", c).ok());
  EXPECT_FALSE(ParseStartPose("1,2,3x", c).ok());
}

}  // namespace
}  // namespace terramesh::rover

namespace terramesh::rover {
namespace {

// The server's defaults are the simulator's: a rover_server with no flags scans exactly what
// sim::LidarSimulator(world, LidarConfig{}) scans (tests/integration relies on it). When the
// simulator's defaults change, RoverServerConfig's must follow.
TEST(ConfigTest, DefaultsAreTheSimulatorsDefaults) {
  const RoverServerConfig c;
  const sim::LidarConfig from_config = LidarConfigOf(c);
  const sim::LidarConfig sim_default;
  EXPECT_EQ(from_config.azimuth_fov_rad, sim_default.azimuth_fov_rad);
  EXPECT_EQ(from_config.elevation_fov_rad, sim_default.elevation_fov_rad);
  EXPECT_EQ(from_config.azimuth_step_rad, sim_default.azimuth_step_rad);
  EXPECT_EQ(from_config.elevation_step_rad, sim_default.elevation_step_rad);
  EXPECT_EQ(from_config.max_range_m, sim_default.max_range_m);
  EXPECT_EQ(from_config.min_range_m, sim_default.min_range_m);
  EXPECT_EQ(from_config.range_noise_sigma_m, sim_default.range_noise_sigma_m);
  EXPECT_EQ(from_config.points_per_second, sim_default.points_per_second);
  EXPECT_EQ(from_config.T_base_scanner.matrix(), sim_default.T_base_scanner.matrix());
  const sim::WorldConfig world = WorldConfigOf(c);
  const sim::WorldConfig world_default;
  EXPECT_EQ(world.seed, world_default.seed);
  EXPECT_EQ(world.size_m, world_default.size_m);
  EXPECT_EQ(world.cell_m, world_default.cell_m);
}

// --robot FILE (config key robot): the simulated sensors and the estimator from a robot file.
TEST(ConfigTest, ARobotFile) {
  RoverServerConfig config;
  ASSERT_TRUE(LoadConfigText("robot: docs/robots/sim.yaml\n", "c.yaml", config).ok());
  EXPECT_EQ(config.robot_file, "docs/robots/sim.yaml");
  RoverServerConfig back;
  ASSERT_TRUE(LoadConfigText(ToYaml(config), "printed", back).ok());
  EXPECT_EQ(back.robot_file, config.robot_file);

  const auto dir = test::TempDir("robot_file");
  config = RoverServerConfig{};
  config.robot_file = (dir / "rotated.yaml").string();
  std::ofstream(config.robot_file)
      << "name: rotated\nimu: {mounting: {rotation_rpy_deg: [90, 0, 90], translation_m: [0.4, "
         "0.3, 0]}, gyro: {noise_density: 2e-3}}\n";
  auto sim = BuildSimulatedRover(config);
  ASSERT_TRUE(sim.ok()) << sim.error().ToString();
  std::ofstream(config.robot_file) << "imu: {mounting: {from_tf: true}}\n";
  auto tf = BuildSimulatedRover(config);
  ASSERT_FALSE(tf.ok());
  EXPECT_NE(tf.error().message.find("from_tf"), std::string::npos);
  std::ofstream(config.robot_file) << "imu: {rate_hz: fast}\n";
  auto bad = BuildSimulatedRover(config);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("--robot: "), std::string::npos);
  EXPECT_NE(bad.error().message.find("imu.rate_hz"), std::string::npos);
}

// A rotated, offset IMU on the simulated body reads gravity along its own axes, and the control
// loop's ImuToBase brings it back to the base frame.
TEST(ConfigTest, AMountedSimulatedImuReadsInItsOwnFrame) {
  sim::AnalyticGround ground(sim::AnalyticGroundConfig{});
  SimBodyConfig config;
  config.imu = sim::MakeImuPreset(sim::ImuPreset::kIdeal);
  estimation::SensorMounting m;
  m.q_base_sensor = Eigen::Quaterniond(RotationFromRollPitchYaw(kPi / 2, 0, kPi / 2));
  m.t_base_sensor_m = Eigen::Vector3d(0.4, 0.3, 0.0);
  config.q_base_imu = m.q_base_sensor;
  config.t_base_imu_m = m.t_base_sensor_m;
  auto body = SimBody::Create(ground, config, 0, 0, 0, 7);
  ASSERT_TRUE(body.ok());
  for (int k = 0; k < 10; ++k) ASSERT_TRUE((*body)->Step(0.01).ok());
  const auto readings = (*body)->TakeImu();
  ASSERT_FALSE(readings.empty());
  const Eigen::Vector3d g_imu = m.q_base_sensor.conjugate() * Eigen::Vector3d(0, 0, 9.80665);
  EXPECT_LT((readings.back().accel_mps2 - g_imu).norm(), 1e-9);
  estimation::ImuToBase to_base(m);
  const estimation::ImuReading b = to_base.Apply(readings.back());
  EXPECT_LT((b.accel_mps2 - Eigen::Vector3d(0, 0, 9.80665)).norm(), 1e-9);
}

}  // namespace
}  // namespace terramesh::rover
