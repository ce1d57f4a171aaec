// One step of the 3D odometry against the plainest baseline, quaternion gyro integration alone
// (docs/bench/guidance.md). A 100 Hz loop has 10 ms per step.
#include <random>

#include <benchmark/benchmark.h>

#include "common/estimation/odometry3d.hpp"
#include "common/estimation/quaternion_integration.hpp"
#include "common/estimation/quaternion_kf.hpp"
#include "common/estimation/track_estimator.hpp"

namespace terramesh::estimation {
namespace {

std::vector<ImuReading> Readings(int n) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<ImuReading> out;
  for (int i = 0; i < n; ++i) {
    out.push_back(ImuReading{0.01 * (i + 1),
                             Eigen::Vector3d(noise(rng), noise(rng), 0.2 + noise(rng)),
                             Eigen::Vector3d(noise(rng), noise(rng), 9.80665 + noise(rng))});
  }
  return out;
}

// Baseline: q ← q ⊗ Exp(ω dt), no covariance, no correction.
void BM_GyroIntegrationOnly(benchmark::State& state) {
  const std::vector<ImuReading> r = Readings(1024);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  size_t i = 0;
  for (auto _ : state) {
    q = IntegrateBodyRate(q, r[i++ & 1023].gyro_radps, 0.01);
    benchmark::DoNotOptimize(q);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GyroIntegrationOnly);

// The filter's propagation (9-state covariance) and one gravity update.
void BM_QuaternionKfPredictAndGravity(benchmark::State& state) {
  const std::vector<ImuReading> r = Readings(1024);
  QuaternionKalmanFilter kf;
  kf.Reset(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  size_t i = 0;
  for (auto _ : state) {
    const ImuReading& m = r[i++ & 1023];
    kf.Predict(m.gyro_radps, 0.2, 0.01);
    benchmark::DoNotOptimize(kf.UpdateGravity(m.accel_mps2, 0.01));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuaternionKfPredictAndGravity);

// A whole estimator step as the rover runs it: wheels (every other step), IMU, compass (1 in 10).
void BM_Odometry3DStep(benchmark::State& state) {
  const std::vector<ImuReading> r = Readings(1 << 16);
  Odometry3D odo;
  odo.Initialize(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.80665), 0.0);
  size_t i = 0;
  double t = 0.0;
  for (auto _ : state) {
    ImuReading m = r[i & 0xFFFF];
    t += 0.01;
    m.t_s = t;
    if (i % 2 == 0) odo.AddWheels(WheelReading{t, 0.2, 0.05});
    benchmark::DoNotOptimize(odo.AddImu(m));
    if (i % 10 == 0) benchmark::DoNotOptimize(odo.AddCompass(CompassReading{t, 0.1}));
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Odometry3DStep);

// The estimator over a robot's log (EstimateTrack): a rotated, offset IMU at 100 Hz with 50 Hz
// wheels, zero-rate updates and the detector on; steps = IMU samples per second, against the
// plain Odometry3D step above in the same run.
void BM_EstimateTrackMountedImu(benchmark::State& state) {
  const std::vector<ImuReading> r = Readings(6000);
  SensorStreams s;
  for (const ImuReading& m : r) s.imu.push_back(ImuInput{m.t_s, m.gyro_radps, m.accel_mps2, {}});
  for (int i = 0; i < 3000; ++i) s.wheels.push_back(WheelReading{0.02 * (i + 1), 0.5, 0.2});
  RobotConfig robot;
  robot.heading.source = HeadingSource::kNone;
  robot.imu.mounting.q_base_sensor =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 1, 0).normalized()));
  robot.imu.mounting.t_base_sensor_m = Eigen::Vector3d(0.4, 0.3, 0.0);
  robot.estimator.disturbance = DisturbanceMode::kDetect;
  robot.estimator.zero_rate_updates = true;
  for (auto _ : state) {
    auto e = EstimateTrack(s, robot);
    benchmark::DoNotOptimize(e.ok());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.size()));
}
BENCHMARK(BM_EstimateTrackMountedImu)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace terramesh::estimation

BENCHMARK_MAIN();
