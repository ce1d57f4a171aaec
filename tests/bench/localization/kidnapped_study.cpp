// The kidnapped rover (docs/results/localization.md): the global localiser's success rate on the
// simulated world and on the real ERC MarsYard heightmap, beside a plain FPFH + RANSAC baseline
// (Open3D, when built with TERRAMESH_BUILD_COMPARISONS). For each world a map of scan meshes
// ray-cast by the project's simulated ILRIS-3D from known views; each trial places the rover
// within 3 m of a random view with a heading within ±30° of it, scans, and localises with no pose
// prior at all. Success: within 0.5 m and 2° of the truth. Not a Google Benchmark (scripts/bench.sh
// passes --benchmark_* flags, ignored here):
//   kidnapped_study [trials]        (default 30; the MarsYard is skipped without TERRAMESH_DATA)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "common/localization/global_localizer.hpp"
#include "common/registration/features.hpp"
#include "common/registration/spin_image.hpp"
#include "tests/common/localization/marsyard.hpp"
#include "tests/common/localization/sim_scenes.hpp"
#include "tests/support/test_data.hpp"

#ifdef TERRAMESH_HAVE_OPEN3D
#include <open3d/Open3D.h>
#endif

namespace terramesh::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Trial {
  Pose3 truth = Pose3::Identity();
  std::vector<Eigen::Vector3d> points_scanner;
};

struct Outcome {
  bool found = false;
  Pose3 T = Pose3::Identity();
  double seconds = 0.0;
};

struct Method {
  Method(std::string n, std::function<Outcome(const Trial&, int trial)> f)
      : name(std::move(n)), run(std::move(f)) {}
  std::string name;
  std::function<Outcome(const Trial&, int trial)> run;
  int ok = 0;
  std::vector<double> err_m, err_deg;
  double total_s = 0.0;
};

void Report(const std::string& world, std::vector<Method>& methods, int trials) {
  for (Method& m : methods) {
    std::sort(m.err_m.begin(), m.err_m.end());
    std::sort(m.err_deg.begin(), m.err_deg.end());
    const double med_m = m.err_m.empty() ? 0.0 : m.err_m[m.err_m.size() / 2];
    const double med_deg = m.err_deg.empty() ? 0.0 : m.err_deg[m.err_deg.size() / 2];
    std::printf("| %s | %s | %d/%d (%.0f %%) | %.3f m, %.2f° | %.2f |\n", world.c_str(),
                m.name.c_str(), m.ok, trials, 100.0 * m.ok / trials, med_m, med_deg,
                m.total_s / trials);
  }
  std::fflush(stdout);
}

int RunWorld(const std::string& name, const sim::World& world,
             const std::vector<Eigen::Vector3d>& views, int trials, uint64_t seed) {
  const sim::LidarSimulator lidar(world, sim::LidarConfig{});
  const test::SimMap sm = test::BuildSimMap(world, lidar, views, seed);
  auto cloud = localization::MapFeatureCloud(sm.map);
  if (!cloud.ok()) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), cloud.error().ToString().c_str());
    return 1;
  }
  const localization::GlobalLocalizationConfig gc;
  auto t0 = Clock::now();
  auto gl = localization::GlobalLocalizer::Build(*cloud, gc);
  if (!gl.ok()) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), gl.error().ToString().c_str());
    return 1;
  }
  std::printf("%s: map of %zu scans, %zu points, %zu basis spin images (%.1f s)\n", name.c_str(),
              views.size(), cloud->size(), gl->map_images(), Seconds(t0));
  std::vector<Method> methods;
  // One call gives both poses: the coarse one (its time is the call's) and the refined one.
  Outcome refined;
  methods.emplace_back("ours, coarse (spin images, RANSAC, verification)", [&](const Trial& t,
                                                                               int) {
    const auto s = Clock::now();
    auto r = gl->Localize(t.points_scanner);
    Outcome o;
    refined = Outcome{};
    if (r.ok()) {
      o.found = refined.found = r->found;
      o.T = r->T_map_scanner_coarse;
      refined.T = r->T_map_scanner;
      if (std::getenv("KIDNAPPED_VERBOSE")) {
        std::printf("  found %d verified %.3f corr %lld inl %lld err %.2f m %.1f deg\n", r->found,
                    r->verified_fraction, static_cast<long long>(r->correspondences),
                    static_cast<long long>(r->ransac_inliers),
                    (r->T_map_scanner.translation() - t.truth.translation()).norm(),
                    RadToDeg(RotationAngleBetween(r->T_map_scanner.linear(), t.truth.linear())));
      }
    }
    o.seconds = Seconds(s);
    return o;
  });
  methods.emplace_back("ours, refined (+ 7-D ICP; same call)",
                       [&](const Trial&, int) { return refined; });
#ifdef TERRAMESH_HAVE_OPEN3D
  namespace o3d = open3d;
  namespace reg = open3d::pipelines::registration;
  // The baseline as Open3D's global registration tutorial sets it, at our resampling voxel v:
  // FPFH over 5 v (at most 100 neighbours), correspondences within 1.5 v, edge-length check 0.9,
  // 100 000 RANSAC iterations at confidence 0.999; our PCA normals for both clouds.
  const double v = gc.voxel_m;
  auto to3d = [](const registration::FeatureCloud& c) {
    auto pc = std::make_shared<o3d::geometry::PointCloud>();
    pc->points_ = c.points;
    pc->normals_ = c.normals;
    return pc;
  };
  const auto map3d = to3d(registration::VoxelDownsample(*cloud, v));
  const auto map_fpfh =
      reg::ComputeFPFHFeature(*map3d, o3d::geometry::KDTreeSearchParamHybrid(5.0 * v, 100));
  methods.emplace_back("Open3D FPFH + RANSAC", [&, map3d, map_fpfh, v](const Trial& t, int trial) {
    const auto s = Clock::now();
    Outcome o;
    auto f = registration::ComputeFeatures(t.points_scanner, Eigen::Vector3d::Zero(), gc.features);
    if (!f.ok()) return o;
    const auto scan3d = to3d(registration::VoxelDownsample(*f, v));
    const auto scan_fpfh =
        reg::ComputeFPFHFeature(*scan3d, o3d::geometry::KDTreeSearchParamHybrid(5.0 * v, 100));
    o3d::utility::random::Seed(trial + 1);
    const reg::CorrespondenceCheckerBasedOnEdgeLength edge(0.9);
    const reg::CorrespondenceCheckerBasedOnDistance distance(1.5 * v);
    const auto r = reg::RegistrationRANSACBasedOnFeatureMatching(
        *scan3d, *map3d, *scan_fpfh, *map_fpfh, true, 1.5 * v,
        reg::TransformationEstimationPointToPoint(false), 3, {edge, distance},
        reg::RANSACConvergenceCriteria(100000, 0.999));
    o.found = r.fitness_ > 0.0;
    o.T.matrix() = r.transformation_;
    o.seconds = Seconds(s);
    return o;
  });
#endif
  std::mt19937_64 rng(seed + 5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<size_t> which(0, views.size() - 1);
  for (int t = 0; t < trials; ++t) {
    const Eigen::Vector3d& view = views[which(rng)];
    auto base = sim::RoverPoseOnGround(world, view.x() + 3.0 * u(rng), view.y() + 3.0 * u(rng),
                                       view.z() + DegToRad(30.0) * u(rng));
    if (!base.ok()) continue;
    auto scan = lidar.AcquireFromBase(*base, seed + 900 + static_cast<uint64_t>(t));
    if (!scan.ok()) continue;
    Trial trial{*scan->T_map_scanner_true, scan->points_scanner};
    for (Method& m : methods) {
      const Outcome o = m.run(trial, t);
      m.total_s += o.seconds;
      const double e_m = (o.T.translation() - trial.truth.translation()).norm();
      const double e_deg = RadToDeg(RotationAngleBetween(o.T.linear(), trial.truth.linear()));
      if (o.found && e_m < 0.5 && e_deg < 2.0) {
        ++m.ok;
        m.err_m.push_back(e_m);
        m.err_deg.push_back(e_deg);
      }
    }
  }
  Report(name, methods, trials);
  return 0;
}

int Main(int argc, char** argv) {
  int trials = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--benchmark", 0) == 0) continue;
    trials = std::max(1, std::atoi(a.c_str()));
  }
  std::printf("kidnapped rover: %d trials per world, success within 0.5 m and 2 deg\n\n", trials);
  std::printf(
      "| world | method | success | median error of the successes | mean time per trial (s) |\n"
      "|---|---|---|---|---|\n");
  int rc = 0;
  auto sim_world = sim::GenerateWorld(test::SmallWorldConfig(3));
  if (!sim_world.ok()) return 1;
  rc |= RunWorld("simulated Mars yard (seed 3)", *sim_world,
                 {{12.0, 12.0, DegToRad(45.0)},
                  {20.0, 10.0, DegToRad(70.0)},
                  {10.0, 20.0, DegToRad(20.0)},
                  {30.0, 30.0, DegToRad(-135.0)}},
                 trials, 100);
  if (!std::filesystem::exists(test::DataDir() / test::kMarsYardDem)) {
    std::printf("ERC MarsYard: skipped, %s absent (set TERRAMESH_DATA)\n",
                (test::DataDir() / test::kMarsYardDem).c_str());
    return rc;
  }
  auto yard = test::MarsYardWorld(test::DataDir());
  if (!yard.ok()) {
    std::fprintf(stderr, "ERC MarsYard: %s\n", yard.error().ToString().c_str());
    return 1;
  }
  rc |= RunWorld("ERC MarsYard heightmap", *yard, test::MarsYardMapViews(), trials, 200);
  return rc;
}

}  // namespace
}  // namespace terramesh::bench

int main(int argc, char** argv) { return terramesh::bench::Main(argc, argv); }
