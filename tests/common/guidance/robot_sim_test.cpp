// The simulator configured by a robot file, and the estimator over a simulated robot's log
// (docs/estimation.md §7): the defaults are the simulator's presets; an IMU mounted rotated
// 90 deg about two axes, 0.5 m off the base, with 3x the noise and a log that starts while moving
// is estimated as accurately as an aligned one (within 10 %).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/core/pose.hpp"
#include "common/estimation/robot_log_streams.hpp"
#include "common/estimation/track_estimator.hpp"
#include "common/estimation/trajectory_eval.hpp"
#include "common/guidance/robot_sim.hpp"
#include "common/guidance/simulated_traverse.hpp"

namespace terramesh::guidance {
namespace {

void ExpectSame(const sim::InertialSensorErrors& a, const sim::InertialSensorErrors& b) {
  EXPECT_EQ(a.noise_density, b.noise_density);
  EXPECT_EQ(a.turn_on_bias_sigma, b.turn_on_bias_sigma);
  EXPECT_EQ(a.bias_instability_sigma, b.bias_instability_sigma);
  EXPECT_EQ(a.bias_instability_tau_s, b.bias_instability_tau_s);
  EXPECT_EQ(a.bias_random_walk, b.bias_random_walk);
  EXPECT_EQ(a.bias_ramp_sigma, b.bias_ramp_sigma);
  EXPECT_EQ(a.scale_factor_sigma, b.scale_factor_sigma);
  EXPECT_EQ(a.misalignment_sigma_rad, b.misalignment_sigma_rad);
}

TEST(RobotSim, TheDefaultRobotIsTheSimulatorsPresets) {
  const estimation::RobotConfig robot;
  const sim::ImuConfig imu = SimImuFor(robot);
  const sim::ImuConfig preset = sim::MakeImuPreset(sim::ImuPreset::kCrossbowImu300);
  EXPECT_EQ(imu.name, preset.name);
  EXPECT_EQ(imu.rate_hz, preset.rate_hz);
  EXPECT_EQ(imu.gravity_mps2, preset.gravity_mps2);
  ExpectSame(imu.gyro, preset.gyro);
  ExpectSame(imu.accel, preset.accel);
  const sim::WheelOdometryConfig w = SimWheelsFor(robot), w0;
  EXPECT_EQ(w.track_width_m, w0.track_width_m);
  EXPECT_EQ(w.speed_noise_mps, w0.speed_noise_mps);
  EXPECT_EQ(w.scale_error_sigma, w0.scale_error_sigma);
  EXPECT_EQ(w.rate_hz, w0.rate_hz);
  const sim::CompassConfig c = SimCompassFor(robot), c0;
  EXPECT_EQ(c.noise_sigma_rad, c0.noise_sigma_rad);
  EXPECT_EQ(c.bias_sigma_rad, c0.bias_sigma_rad);
  EXPECT_EQ(c.motor_disturbance_sigma_rad, c0.motor_disturbance_sigma_rad);
  EXPECT_EQ(c.motor_disturbance_tau_s, c0.motor_disturbance_tau_s);
  EXPECT_EQ(c.rate_hz, c0.rate_hz);
  const sim::SlipConfig s = SimSlipFor(robot), s0;
  EXPECT_EQ(s.slip_flat, s0.slip_flat);
  EXPECT_EQ(s.slip_per_grade, s0.slip_per_grade);
  EXPECT_EQ(s.slip_per_roughness_m, s0.slip_per_roughness_m);
  EXPECT_EQ(s.slip_noise_sigma, s0.slip_noise_sigma);
  EXPECT_EQ(s.slip_noise_tau_s, s0.slip_noise_tau_s);
  EXPECT_EQ(s.lateral_slide_gain, s0.lateral_slide_gain);
  EXPECT_EQ(s.skid_factor, s0.skid_factor);
  EXPECT_EQ(s.yaw_noise_sigma, s0.yaw_noise_sigma);
  EXPECT_EQ(s.max_slip, s0.max_slip);
  // The traverses' filter for that IMU is the robot file's.
  const estimation::QuaternionKfConfig a = estimation::FilterConfigFor(robot.imu);
  const estimation::QuaternionKfConfig b = FilterConfigForImu(preset);
  EXPECT_EQ(a.gyro_noise_density, b.gyro_noise_density);
  EXPECT_EQ(a.gyro_bias_random_walk, b.gyro_bias_random_walk);
  EXPECT_EQ(a.initial_bias_sigma_radps, b.initial_bias_sigma_radps);
  EXPECT_EQ(a.gravity_mps2, b.gravity_mps2);
}

TEST(RobotSim, TheMountingRoundTrips) {
  estimation::SensorMounting m;
  m.q_base_sensor = Eigen::Quaterniond(RotationFromRollPitchYaw(kPi / 2, 0.3, kPi / 2));
  m.t_base_sensor_m = Eigen::Vector3d(0.4, 0.3, -0.1);
  const Eigen::Vector3d w(0.1, -0.2, 0.7), f(0.3, 0.2, 9.7), alpha(0.5, -1.0, 2.0);
  Eigen::Vector3d wi, fi;
  BaseTruthToImu(m, w, f, alpha, wi, fi);
  estimation::ImuInput in;
  in.gyro_radps = wi;
  in.accel_mps2 = fi;
  const estimation::ImuReading back = estimation::ToBaseFrame(in, m, alpha);
  EXPECT_LT((back.gyro_radps - w).norm(), 1e-12);
  EXPECT_LT((back.accel_mps2 - f).norm(), 1e-12);
}

// A 6-minute drive on a sloped plane with turns and stops; the log starts 5 s into the first leg.
SimDriveConfig Drive() {
  SimDriveConfig d;
  d.rover.max_speed_mps = 0.6;
  d.start_x_m = 10;
  d.start_y_m = 10;
  d.record_from_s = 5.0;
  const DriveCommandSpan legs[] = {
      {30, 0.5, 0.0}, {6, 0.3, 0.5},  {40, 0.5, 0.0},   {5, 0, 0}, {8, 0.4, -0.4}, {50, 0.5, 0.05},
      {5, 0, 0},      {10, 0.3, 0.6}, {40, 0.5, -0.05}, {5, 0, 0}, {12, 0.4, 0.5}, {60, 0.5, 0.0},
      {5, 0, 0},      {9, 0.3, -0.6}, {45, 0.5, 0.02},  {5, 0, 0}};
  for (const auto& l : legs) d.commands.push_back(l);
  return d;
}

estimation::RobotConfig NoisyRobot() {
  estimation::RobotConfig r;
  r.name = "noisy";
  r.imu.gyro.noise_density *= 3.0;
  r.imu.gyro.bias_instability_sigma *= 3.0;
  r.imu.accel.noise_density *= 3.0;
  r.imu.accel.turn_on_bias_sigma *= 3.0;
  r.heading.source = estimation::HeadingSource::kNone;
  r.estimator.disturbance = estimation::DisturbanceMode::kDetect;
  r.estimator.zero_rate_updates = true;
  return r;
}

struct DriveRun {
  double ate_m = 0.0;
  double distance_m = 0.0;
  double final_m = 0.0;
  estimation::TrackEstimate est;
};

DriveRun Estimate(const sim::Ground& ground, const estimation::RobotConfig& robot, uint64_t seed) {
  auto log = SimulateDriveLog(ground, robot, Drive(), seed);
  TM_CHECK(log.ok()) << log.error().ToString();
  auto streams = estimation::StreamsFromLog(log->log, robot);
  TM_CHECK(streams.ok()) << streams.error().ToString();
  // The true initial yaw is known to the estimator as the given yaw (no heading sensor).
  estimation::RobotConfig r = robot;
  r.estimator.initial_rpy_rad.z() =
      YawOf(MakePose(Eigen::Vector3d::Zero(), log->truth.front().q->toRotationMatrix()));
  auto est = estimation::EstimateTrack(streams->streams, r);
  TM_CHECK(est.ok()) << est.error().ToString();
  std::vector<estimation::TrackPoint> track;
  for (const auto& row : est->rows) track.push_back({row.t_s, row.p_map, row.q_map_base});
  auto ev = estimation::EvaluateTrajectory(track, log->truth);
  TM_CHECK(ev.ok()) << ev.error().ToString();
  return DriveRun{ev->ate_2d.rmse_m, ev->distance_m, ev->final_error_m, *est};
}

TEST(RobotSim, ARotatedOffsetNoisyImuStartingWhileMovingIsAsAccurateAsAnAlignedOne) {
  sim::AnalyticGroundConfig gc;
  gc.grade_x = 0.04;
  gc.grade_y = -0.03;
  gc.ramp_height_m = 1.5;
  gc.ramp_center_m = 40.0;
  gc.ramp_width_m = 15.0;
  const sim::AnalyticGround ground(gc);
  estimation::RobotConfig aligned = NoisyRobot();
  estimation::RobotConfig rotated = NoisyRobot();
  rotated.imu.mounting.q_base_sensor =
      Eigen::Quaterniond(RotationFromRollPitchYaw(kPi / 2, 0.0, kPi / 2));
  rotated.imu.mounting.t_base_sensor_m = Eigen::Vector3d(0.4, 0.3, 0.0);  // 0.5 m
  double sum_aligned = 0.0, sum_rotated = 0.0, distance = 0.0;
  const int seeds = 6;
  for (uint64_t seed = 1; seed <= static_cast<uint64_t>(seeds); ++seed) {
    const DriveRun a = Estimate(ground, aligned, seed);
    const DriveRun r = Estimate(ground, rotated, seed);
    sum_aligned += a.ate_m;
    sum_rotated += r.ate_m;
    distance += a.distance_m;
    EXPECT_EQ(a.est.initial_attitude_source, "first sample (the log starts moving)");
    EXPECT_EQ(r.est.initial_attitude_source, "first sample (the log starts moving)");
    EXPECT_GT(r.est.stats.zero_rate_applied, 0);
    std::printf("seed %llu: ATE aligned %.3f m, rotated %.3f m over %.1f m\n",
                static_cast<unsigned long long>(seed), a.ate_m, r.ate_m, a.distance_m);
  }
  const double mean_aligned = sum_aligned / seeds, mean_rotated = sum_rotated / seeds;
  std::printf("mean ATE: aligned %.3f m, rotated %.3f m (%.1f %% apart), %.1f m per drive\n",
              mean_aligned, mean_rotated, 100.0 * (mean_rotated / mean_aligned - 1.0),
              distance / seeds);
  EXPECT_LT(std::abs(mean_rotated / mean_aligned - 1.0), 0.10);
  EXPECT_LT(mean_aligned, 0.01 * distance / seeds);  // within 1 % of the distance
}

TEST(RobotSim, AnUnmodelledMountingIsCaught) {
  // The negative control: an IMU pitched 60 deg on the chassis, estimated as if it were aligned.
  // (A roll or yaw mounting alone is absorbed: gravity finds the true vertical and the rigid
  // alignment the heading; a pitch sends the wheel speed along the IMU's tilted x axis.)
  sim::AnalyticGroundConfig gc;
  const sim::AnalyticGround ground(gc);
  estimation::RobotConfig rotated = NoisyRobot();
  rotated.imu.mounting.q_base_sensor =
      Eigen::Quaterniond(RotationFromRollPitchYaw(0.0, DegToRad(60.0), 0.0));
  auto log = SimulateDriveLog(ground, rotated, Drive(), 1);
  ASSERT_TRUE(log.ok());
  estimation::RobotConfig wrong = NoisyRobot();
  auto streams = estimation::StreamsFromLog(log->log, wrong);
  ASSERT_TRUE(streams.ok());
  auto est = estimation::EstimateTrack(streams->streams, wrong);
  ASSERT_TRUE(est.ok());
  std::vector<estimation::TrackPoint> track;
  for (const auto& row : est->rows) track.push_back({row.t_s, row.p_map, row.q_map_base});
  auto ev = estimation::EvaluateTrajectory(track, log->truth);
  ASSERT_TRUE(ev.ok());
  const DriveRun modelled = Estimate(ground, rotated, 1);
  std::printf("pitched 60 deg: ATE %.3f m modelled, %.3f m unmodelled\n", modelled.ate_m,
              ev->ate_2d.rmse_m);
  EXPECT_GT(ev->ate_2d.rmse_m, 5.0 * modelled.ate_m);
}

TEST(RobotSim, GeodeticToEnuKnownAnswers) {
  // 1e-4 deg of latitude at 45 deg N: the WGS84 meridian radius M = a(1 − e²)/(1 − e² sin²φ)^1.5.
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double s2 = 0.5;
  const double M = a * (1 - e2) / std::pow(1 - e2 * s2, 1.5);
  const Eigen::Vector3d n = estimation::GeodeticToEnu(45.0001, 7.0, 100.0, 45.0, 7.0, 100.0);
  EXPECT_NEAR(n.y(), (M + 100.0) * DegToRad(1e-4), 1e-5);
  EXPECT_NEAR(n.x(), 0.0, 1e-6);
  // 1e-4 deg of longitude: N cos φ, N = a / √(1 − e² sin²φ).
  const Eigen::Vector3d e = estimation::GeodeticToEnu(45.0, 7.0001, 100.0, 45.0, 7.0, 100.0);
  EXPECT_NEAR(e.x(), (a / std::sqrt(1 - e2 * s2) + 100.0) * std::sqrt(s2) * DegToRad(1e-4), 1e-5);
  const Eigen::Vector3d u = estimation::GeodeticToEnu(45.0, 7.0, 110.0, 45.0, 7.0, 100.0);
  EXPECT_NEAR(u.z(), 10.0, 1e-6);
}

// The IMU's own orientation as the heading source, and GPS fixes as a position input.
TEST(RobotSim, AnImuOrientationHeadingAndGpsFixes) {
  sim::AnalyticGroundConfig gc;
  gc.grade_x = 0.03;
  const sim::AnalyticGround ground(gc);
  estimation::RobotConfig robot = NoisyRobot();
  robot.imu.mounting.q_base_sensor =
      Eigen::Quaterniond(RotationFromRollPitchYaw(kPi / 2, 0.0, kPi / 2));
  auto log = SimulateDriveLog(ground, robot, Drive(), 3);
  ASSERT_TRUE(log.ok());
  // An AHRS output: the true attitude of the IMU, with a constant 1.5 deg yaw error.
  const Eigen::Quaterniond yaw_error(Eigen::AngleAxisd(DegToRad(1.5), Eigen::Vector3d::UnitZ()));
  for (size_t i = 0; i < log->log.imu.size(); ++i) {
    ImuMessage& m = log->log.imu[i];
    m.orientation = yaw_error * *log->truth[i].q * robot.imu.mounting.q_base_sensor;
    m.orientation_covariance.fill(0.0);
  }
  estimation::RobotConfig with_heading = robot;
  with_heading.heading.source = estimation::HeadingSource::kImuOrientation;
  with_heading.heading.sigma_rad = DegToRad(2.0);
  with_heading.heading.policy = estimation::CompassPolicy::kAlways;
  with_heading.heading.max_rate_hz = 1.0;
  auto streams = estimation::StreamsFromLog(log->log, with_heading);
  ASSERT_TRUE(streams.ok());
  auto est = estimation::EstimateTrack(streams->streams, with_heading);
  ASSERT_TRUE(est.ok()) << est.error().ToString();
  EXPECT_EQ(est->initial_yaw_source, "imu orientation");
  EXPECT_GT(est->heading_applied, 300);
  EXPECT_GT(est->heading_skipped_rate, est->heading_applied);
  // The estimate follows the heading source (its 1.5 deg error included) within its own σ.
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < est->rows.size(); ++i) {
    if (est->rows[i].t_s < 30.0) continue;
    const double yt = YawOf(MakePose(Eigen::Vector3d::Zero(), log->truth[i].q->toRotationMatrix()));
    const double ye =
        YawOf(MakePose(Eigen::Vector3d::Zero(), est->rows[i].q_map_base.toRotationMatrix()));
    const double err = RadToDeg(WrapAngle(ye - yt));
    EXPECT_LT(std::abs(err - 1.5), 3.0 * RadToDeg(est->rows[i].yaw_sigma_rad)) << est->rows[i].t_s;
    sum += err;
    ++n;
  }
  EXPECT_NEAR(sum / n, 1.5, 0.2);

  // GPS: the truth every second with 0.5 m of noise (and one 30 m outlier the gate refuses),
  // fused: the ATE against the truth falls below the fixes' noise.
  estimation::RobotConfig gps = robot;
  gps.gps.fuse = true;
  gps.gps.sigma_m = 0.5;
  estimation::SensorStreams s = streams->streams;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.5);
  const Eigen::Vector3d origin = log->truth.front().p_m;
  double next = 0.0;
  for (const auto& p : log->truth) {
    if (p.t_s < next) continue;
    next = p.t_s + 1.0;
    estimation::PositionInput fix;
    fix.t_s = p.t_s;
    fix.p_map = p.p_m - origin + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (s.gps.size() == 100) fix.p_map.x() += 30.0;
    s.gps.push_back(fix);
  }
  auto fused = estimation::EstimateTrack(s, gps);
  ASSERT_TRUE(fused.ok()) << fused.error().ToString();
  EXPECT_EQ(fused->stats.position_gated, 1);
  EXPECT_GT(fused->stats.position_applied, 250);
  std::vector<estimation::TrackPoint> track, truth;
  for (const auto& row : fused->rows) track.push_back({row.t_s, row.p_map, row.q_map_base});
  for (auto p : log->truth) {
    p.p_m -= origin;
    truth.push_back(p);
  }
  auto ev = estimation::EvaluateTrajectory(track, truth);
  ASSERT_TRUE(ev.ok());
  std::printf("GPS fused: %lld applied, %lld gated; ATE %.3f m, max %.3f m\n",
              static_cast<long long>(fused->stats.position_applied),
              static_cast<long long>(fused->stats.position_gated), ev->ate_2d.rmse_m,
              ev->ate_2d.max_m);
  EXPECT_LT(ev->ate_2d.rmse_m, 0.5);
}

}  // namespace
}  // namespace terramesh::guidance
