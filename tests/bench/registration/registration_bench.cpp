// Registration speed (docs/bench/registration.md): nanoflann 1-NN in 3-D and 7-D over 50k
// queries, and the three ICP variants on two ~50k-point terrain scans, on 1 and 2 threads
// (/threads:N), beside Open3D's point-to-plane ICP and GICP when built with
// TERRAMESH_BUILD_COMPARISONS. Open3D's thread count is OpenMP's, fixed for the process by
// OMP_NUM_THREADS: its /threads:N benchmarks refuse to run unless OMP_NUM_THREADS=N
// (scripts/bench.sh runs the binary once per thread count). Every ICP benchmark reports wall
// time (the thread counts' measure) and the main thread's CPU time.
#include <benchmark/benchmark.h>

#include "common/registration/icp.hpp"
#include "common/registration/kdtree.hpp"
#include "tests/bench/registration/bench_scenes.hpp"

#ifdef TERRAMESH_HAVE_OPEN3D
#include <omp.h>

#include <open3d/Open3D.h>
#endif

namespace terramesh::bench {
namespace {

const ScanPair& Pair50k() {
  static const ScanPair p = MakeScanPair(0.16);
  return p;
}

// A fixed initial error of 0.3 m / 3° (within every method's basin) for the timing runs.
Pose3 Init() {
  return MakePose(0.2, -0.15, 0.15, DegToRad(1.0), DegToRad(-1.0), DegToRad(2.5)) *
         Pair50k().T_target_source_true;
}

void ReportAccuracy(benchmark::State& state, const Pose3& T) {
  const Pose3& truth = Pair50k().T_target_source_true;
  state.counters["err_mm"] = 1e3 * (T.translation() - truth.translation()).norm();
  state.counters["err_deg"] = RadToDeg(RotationAngleBetween(T.linear(), truth.linear()));
  state.counters["points"] = static_cast<double>(Pair50k().source.size());
}

void NearestNeighbour(benchmark::State& state, registration::MetricWeights w) {
  const ScanPair& p = Pair50k();
  auto tree = registration::FeatureTree::Build(p.target, w);
  TM_CHECK(tree.ok());
  // Queries where ICP makes them: the source at its true pose in the target frame.
  const registration::FeatureCloud q =
      registration::TransformCloud(p.source, p.T_target_source_true);
  for (auto _ : state) {
    double sum = 0.0;
    for (size_t i = 0; i < q.size(); ++i) {
      sum += tree->Nearest(q.points[i], q.normals[i], q.curvature[i]).distance2;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["queries"] = static_cast<double>(q.size());
  state.counters["points"] = static_cast<double>(p.target.size());
}
void BM_Nanoflann3D_1NN(benchmark::State& s) { NearestNeighbour(s, {0.0, 0.0}); }
void BM_Nanoflann7D_1NN(benchmark::State& s) { NearestNeighbour(s, {0.04, 1.0}); }
BENCHMARK(BM_Nanoflann3D_1NN)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Nanoflann7D_1NN)->Unit(benchmark::kMillisecond);

void Icp(benchmark::State& state, registration::IcpMethod method) {
  const ScanPair& p = Pair50k();
  registration::IcpConfig cfg;
  cfg.method = method;
  cfg.threads = static_cast<int32_t>(state.range(0));
  Pose3 T = Pose3::Identity();
  int32_t iterations = 0;
  for (auto _ : state) {
    // The whole registration, target tree included (as Open3D's calls below build theirs).
    auto r = registration::Register(p.source, p.target, Init(), cfg);
    TM_CHECK(r.ok());
    T = r->T_target_source;
    iterations = r->iterations;
  }
  ReportAccuracy(state, T);
  state.counters["iterations"] = iterations;
  state.counters["threads"] = static_cast<double>(state.range(0));
}
void BM_Icp7D(benchmark::State& s) { Icp(s, registration::IcpMethod::kSevenD); }
void BM_IcpPointToPlane(benchmark::State& s) { Icp(s, registration::IcpMethod::kPointToPlane); }
void BM_IcpPointToPoint(benchmark::State& s) { Icp(s, registration::IcpMethod::kPointToPoint); }
BENCHMARK(BM_Icp7D)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(
    benchmark::kMillisecond);
BENCHMARK(BM_IcpPointToPlane)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IcpPointToPoint)
    ->ArgName("threads")
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

#ifdef TERRAMESH_HAVE_OPEN3D
namespace o3d = open3d;
std::shared_ptr<o3d::geometry::PointCloud> ToOpen3D(const registration::FeatureCloud& c) {
  auto pc = std::make_shared<o3d::geometry::PointCloud>();
  pc->points_ = c.points;
  pc->normals_ = c.normals;  // the same PCA normals as ours (k = 16, toward the sensor)
  return pc;
}
void Open3DIcp(benchmark::State& state, bool gicp, double max_distance_m) {
  const int threads = static_cast<int>(state.range(0));
  if (omp_get_max_threads() != threads) {
    state.SkipWithError(("Open3D would run " + std::to_string(omp_get_max_threads()) +
                         " threads: run with OMP_NUM_THREADS=" + std::to_string(threads))
                            .c_str());
    return;
  }
  const ScanPair& p = Pair50k();
  const auto src = ToOpen3D(p.source), tgt = ToOpen3D(p.target);
  const o3d::pipelines::registration::ICPConvergenceCriteria criteria(1e-6, 1e-6, 60);
  Pose3 T = Pose3::Identity();
  for (auto _ : state) {
    const Eigen::Matrix4d init = Init().matrix();
    const auto r =
        gicp ? o3d::pipelines::registration::RegistrationGeneralizedICP(
                   *src, *tgt, max_distance_m, init,
                   o3d::pipelines::registration::TransformationEstimationForGeneralizedICP(),
                   criteria)
             : o3d::pipelines::registration::RegistrationICP(
                   *src, *tgt, max_distance_m, init,
                   o3d::pipelines::registration::TransformationEstimationPointToPlane(), criteria);
    T.matrix() = r.transformation_;
  }
  ReportAccuracy(state, T);
  state.counters["threads"] = threads;
}
void BM_Open3D_PointToPlane(benchmark::State& s) { Open3DIcp(s, false, 0.5); }
void BM_Open3D_GICP(benchmark::State& s) { Open3DIcp(s, true, 0.5); }
BENCHMARK(BM_Open3D_PointToPlane)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Open3D_GICP)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Open3D_KDTree3D_1NN(benchmark::State& state) {
  const ScanPair& p = Pair50k();
  const auto tgt = ToOpen3D(p.target);
  o3d::geometry::KDTreeFlann tree(*tgt);
  std::vector<int> idx(1);
  std::vector<double> d2(1);
  const auto queries = registration::TransformCloud(p.source, p.T_target_source_true).points;
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& q : queries) {
      tree.SearchKNN(q, 1, idx, d2);
      sum += d2[0];
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_Open3D_KDTree3D_1NN)->Unit(benchmark::kMillisecond);
#endif

}  // namespace
}  // namespace terramesh::bench

BENCHMARK_MAIN();
