// Planning speed (docs/bench/planning.md): our Dijkstra / A* against Boost's
// dijkstra_shortest_paths / astar_search on the same CSR graph and costs, point location against
// CGAL's AABB tree, the whole plan (locate, search, simplify, segment) at 100k and 1M triangles,
// and A* against Dijkstra on the paper's example. Ratios are measured in the same run: the Speedup
// benchmarks interleave ours and the baseline in every iteration.
#include <benchmark/benchmark.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <random>

#include "common/planning/planner.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/pipeline.hpp"
#include "tests/common/planning/footprint_reference.hpp"

namespace terramesh::planning {
namespace {

struct Fixture {
  std::string name;
  sim::World world;
  std::unique_ptr<TerrainGraph> graph;
  std::unique_ptr<PointLocator> locator;
  CostProfile profile;
  std::unique_ptr<CostModel> warm;  // every cost computed
  std::vector<float> costs;
  Eigen::Vector3d start, goal;
  int32_t start_face = -1, goal_face = -1;
  // The end-to-end target for a plan on this graph, on its reference machine: 20 ms at
  // 100k triangles, 200 ms at 1M (BM_Plan_Cold scales it to this machine).
  double target_s = 0.020;
  std::vector<Eigen::Vector3d> queries;  // points on the ground for point location
};

// This thread's CPU time: the machines are shared, so wall time includes other jobs.
double Now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The paper's kind of graph: one simulated ILRIS-3D scan of ~49.5k returns (0.177 deg steps from
// (20, 60) facing east on the default world, as `reproduce terrain` does), Delaunay + shadow
// filter, not decimated: ~97k triangles.
TriangleMesh ScanMesh(const sim::World& world) {
  sim::LidarConfig lc;
  lc.azimuth_step_rad = lc.elevation_step_rad = DegToRad(0.177);
  const sim::LidarSimulator lidar(world, lc);
  const Pose3 base = sim::RoverPoseOnGround(world, 20.0, 60.0, 0.0).value();
  Scan scan = lidar.AcquireFromBase(base, 1).value();
  scan.id = 0;
  terrain::TerrainMeshConfig tc;
  tc.decimate = false;
  return terrain::BuildTerrainMesh(scan, tc).value().mesh;
}

// 0: ~97k triangles (51.5 m world), 1: ~1M (165 m), 2: the paper's default 120 m world,
// 3: a ~97k-triangle scan mesh.
const Fixture& Get(int which) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& slot = cache[which];
  if (slot) return *slot;
  slot = std::make_unique<Fixture>();
  Fixture& f = *slot;
  sim::WorldConfig config;
  Eigen::Vector2d s, g;
  if (which == 3) {
    f.name = "scan_97k";
    s = {24.0, 60.0}, g = {48.0, 58.0};
  } else if (which == 0) {
    f.name = "world_97k";
    config.size_m = 51.5;
    s = {3.0, 3.0}, g = {48.0, 47.0};
  } else if (which == 1) {
    f.name = "world_1m";
    f.target_s = 0.200;
    config.size_m = 165.0;
    s = {5.0, 5.0}, g = {160.0, 155.0};
  } else {
    f.name = "paper_120m";
    s = {15.0, 5.0}, g = {80.0, 100.0};
  }
  if (config.size_m < 110.0) config.cliff_enabled = config.overhang_enabled = false;
  f.world = std::move(sim::GenerateWorld(config).value());
  f.graph = std::make_unique<TerrainGraph>(
      std::move(TerrainGraph::Build(which == 3 ? ScanMesh(f.world) : f.world.mesh).value()));
  f.graph->Grid();  // the footprint index is part of the map build
  f.locator = std::make_unique<PointLocator>(*f.graph);
  f.profile = ParseCostProfile("distance_slope").value();
  f.warm = std::make_unique<CostModel>(*f.graph, f.profile);
  f.warm->PrecomputeAll();
  f.costs = f.warm->AllEdgeCosts();
  auto place = [&](Eigen::Vector2d p, Eigen::Vector3d* out, int32_t* face) {
    for (int k = 0; k < 40; ++k, p.x() += 0.3) {
      const double z = f.world.GroundHeight(p.x(), p.y()).value();
      auto loc = f.locator->Locate(p.x(), p.y(), z);
      if (loc.ok() && f.warm->Passable(loc->face)) {
        *out = loc->point;
        *face = loc->face;
        return;
      }
    }
    std::abort();
  };
  place(s, &f.start, &f.start_face);
  place(g, &f.goal, &f.goal_face);
  // Query points on the mesh: face centres drawn at random (a scan covers only part of the world).
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int32_t> pick(0, f.graph->face_count() - 1);
  while (f.queries.size() < 1024) {
    const int32_t face = pick(rng);
    if (f.graph->Component(face) != f.graph->largest_component()) continue;
    f.queries.push_back(f.graph->Centroid(face));
  }
  return f;
}

void Common(benchmark::State& state, const Fixture& f) {
  state.counters["faces"] = static_cast<double>(f.graph->face_count());
  state.SetLabel(f.name);
}

// --- search: ours and Boost on precomputed (warm) costs --------------------------------------

void BM_AStar_Ours(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  SearchResult r;
  for (auto _ : state) {
    r = searcher.Run(*f.warm, f.start_face, f.goal_face, SearchAlgorithm::kAStar);
    benchmark::DoNotOptimize(r.cost);
  }
  Common(state, f);
  state.counters["expanded"] = static_cast<double>(r.nodes_expanded);
  state.counters["cost"] = r.cost;
}

void BM_AStar_BoostCsr(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  int64_t expanded = 0;
  double cost = 0;
  for (auto _ : state) {
    cost = BoostAStar(*f.graph, f.costs, f.start_face, f.goal_face, f.warm->h_distance(),
                      f.warm->h_climb(), &expanded, nullptr);
    benchmark::DoNotOptimize(cost);
  }
  Common(state, f);
  state.counters["expanded"] = static_cast<double>(expanded);
  state.counters["cost"] = cost;
}

void BM_Dijkstra_Ours(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  SearchResult r;
  for (auto _ : state) {
    r = searcher.Run(*f.warm, f.start_face, f.goal_face, SearchAlgorithm::kDijkstra);
    benchmark::DoNotOptimize(r.cost);
  }
  Common(state, f);
  state.counters["expanded"] = static_cast<double>(r.nodes_expanded);
  state.counters["cost"] = r.cost;
}

void BM_Dijkstra_BoostCsr(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  int64_t expanded = 0;
  double cost = 0;
  for (auto _ : state) {
    cost = BoostDijkstra(*f.graph, f.costs, f.start_face, f.goal_face, &expanded, nullptr);
    benchmark::DoNotOptimize(cost);
  }
  Common(state, f);
  state.counters["expanded"] = static_cast<double>(expanded);
  state.counters["cost"] = cost;
}

void BM_DijkstraFull_Ours(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  std::vector<double> dist;
  for (auto _ : state) {
    searcher.FullDijkstra(*f.warm, f.start_face, &dist);
    benchmark::DoNotOptimize(dist.data());
  }
  Common(state, f);
}

void BM_DijkstraFull_BoostCsr(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  std::vector<double> dist;
  for (auto _ : state) {
    BoostDijkstraFull(*f.graph, f.costs, f.start_face, &dist);
    benchmark::DoNotOptimize(dist.data());
  }
  Common(state, f);
}

// Interleaved: every iteration runs ours then Boost's, each timed in thread CPU time;
// speedup = Boost / ours.
template <class Ours, class Theirs>
void Interleave(benchmark::State& state, const Fixture& f, Ours ours, Theirs theirs) {
  double t_ours = 0.0, t_theirs = 0.0, c_ours = 0.0, c_theirs = 0.0;
  for (auto _ : state) {
    double t0 = Now();
    c_ours = ours();
    t_ours += Now() - t0;
    t0 = Now();
    c_theirs = theirs();
    t_theirs += Now() - t0;
  }
  const auto n = static_cast<double>(state.iterations());
  Common(state, f);
  state.counters["ours_ms"] = 1e3 * t_ours / n;
  state.counters["boost_ms"] = 1e3 * t_theirs / n;
  state.counters["speedup"] = t_theirs / t_ours;
  state.counters["cost_rel_diff"] = std::abs(c_ours - c_theirs) / std::max(1e-12, c_theirs);
}

void BM_Speedup_AStar(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  int64_t expanded = 0;
  Interleave(
      state, f,
      [&] {
        return searcher.Run(*f.warm, f.start_face, f.goal_face, SearchAlgorithm::kAStar).cost;
      },
      [&] {
        return BoostAStar(*f.graph, f.costs, f.start_face, f.goal_face, f.warm->h_distance(),
                          f.warm->h_climb(), &expanded, nullptr);
      });
}

void BM_Speedup_DijkstraFull(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  std::vector<double> a, b;
  Interleave(
      state, f,
      [&] {
        searcher.FullDijkstra(*f.warm, f.start_face, &a);
        return a[static_cast<size_t>(f.goal_face)];
      },
      [&] {
        BoostDijkstraFull(*f.graph, f.costs, f.start_face, &b);
        return b[static_cast<size_t>(f.goal_face)];
      });
}

void BM_Speedup_Dijkstra(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  int64_t expanded = 0;
  Interleave(
      state, f,
      [&] {
        return searcher.Run(*f.warm, f.start_face, f.goal_face, SearchAlgorithm::kDijkstra).cost;
      },
      [&] {
        return BoostDijkstra(*f.graph, f.costs, f.start_face, f.goal_face, &expanded, nullptr);
      });
}

// --- point location --------------------------------------------------------------------------

// Build (the jump samples) and locate start and goal: what one plan pays.
void BM_Locate_BuildAndTwoQueries(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    PointLocator locator(*f.graph);
    auto a = locator.Locate(f.start.x(), f.start.y(), f.start.z());
    auto b = locator.Locate(f.goal.x(), f.goal.y(), f.goal.z());
    benchmark::DoNotOptimize(a->face + b->face);
  }
  Common(state, f);
}

void BM_Locate_Query(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  size_t i = 0;
  int64_t grid = 0, steps = 0, n = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& q = f.queries[i++ & 1023];
    auto loc = f.locator->Locate(q.x(), q.y(), q.z());
    benchmark::DoNotOptimize(loc->face);
    grid += loc->used_grid ? 1 : 0;
    steps += loc->walk_steps;
    ++n;
  }
  Common(state, f);
  state.counters["grid_fallbacks"] = static_cast<double>(grid) / static_cast<double>(n);
  state.counters["walk_steps"] = static_cast<double>(steps) / static_cast<double>(n);
}

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

std::vector<Triangle> Triangles(const TriangleMesh& m) {
  std::vector<Triangle> t;
  t.reserve(m.faces.size());
  auto p = [&](int32_t v) {
    const auto& q = m.vertices[static_cast<size_t>(v)];
    return K::Point_3(q.x(), q.y(), q.z());
  };
  for (const Face& f : m.faces) t.emplace_back(p(f[0]), p(f[1]), p(f[2]));
  return t;
}

void BM_Locate_CgalAabbBuild(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  const std::vector<Triangle> tris = Triangles(f.graph->mesh());
  for (auto _ : state) {
    AabbTree tree(tris.cbegin(), tris.cend());
    tree.build();
    benchmark::DoNotOptimize(tree.size());
  }
  Common(state, f);
}

// A vertical ray from 1 m above the ground point down: the first face hit.
void BM_Locate_CgalAabbQuery(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  const std::vector<Triangle> tris = Triangles(f.graph->mesh());
  AabbTree tree(tris.cbegin(), tris.cend());
  tree.build();
  tree.accelerate_distance_queries();
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& q = f.queries[i++ & 1023];
    const K::Ray_3 ray(K::Point_3(q.x(), q.y(), q.z() + 1.0), K::Direction_3(0, 0, -1));
    auto hit = tree.first_intersected_primitive(ray);
    benchmark::DoNotOptimize(hit);
  }
  Common(state, f);
}

// --- the whole plan ---------------------------------------------------------------------------

PlanRequest Request(const Fixture& f) {
  PlanRequest r;
  r.start_x_m = f.start.x(), r.start_y_m = f.start.y(), r.start_z_m = f.start.z();
  r.goal_x_m = f.goal.x(), r.goal_y_m = f.goal.y(), r.goal_z_m = f.goal.z();
  return r;
}

void ReportPlan(benchmark::State& state, const Fixture& f, const PlanResult& p) {
  Common(state, f);
  state.SetLabel(f.name + " " + std::string(ToString(p.direction)));
  state.counters["locate_ms"] = 1e3 * p.timings.locate_s;
  state.counters["search_ms"] = 1e3 * p.timings.search_s;
  state.counters["simplify_ms"] = 1e3 * p.timings.simplify_s;
  state.counters["segment_ms"] = 1e3 * p.timings.segment_s;
  state.counters["expanded"] = static_cast<double>(p.nodes_expanded);
  state.counters["waypoints"] = static_cast<double>(p.waypoints.size());
  state.counters["segments"] = static_cast<double>(p.segments.size());
  state.counters["length_m"] = p.length_m;
}

// Replanning on a map whose costs are cached (the rover's normal case).
void BM_Plan_Warm(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  Searcher searcher(f.graph->face_count());
  PointLocator locator(*f.graph);
  const PlanRequest req = Request(f);
  PlanResult last;
  for (auto _ : state) {
    auto p = PlanPath(*f.warm, locator, searcher, req);
    last = std::move(p.value());
  }
  ReportPlan(state, f, last);
}

// The first plan on a fresh map: every cost and footprint the search touches is computed.
// The issue states its targets (20 ms at 100k triangles, 200 ms at 1M) for a machine on which
// Boost's full Dijkstra of a 97k graph takes 7.3 ms; these machines' speed varies by 2x from run
// to run, so every iteration also times that baseline (world_97k, thread CPU time) and the
// counters give the target scaled by it (target_ms = target x baseline / 7.3 ms) and the plan's
// time over it (of_target < 1: met).
void BM_Plan_Cold(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  const Fixture& calib = Get(0);
  Searcher searcher(f.graph->face_count());
  const PlanRequest req = Request(f);
  PlanResult last;
  double computed = 0, plan_s = 0, baseline_s = 0;
  std::vector<double> dist;
  for (auto _ : state) {
    const double t0 = Now();
    CostModel model(*f.graph, f.profile);
    PointLocator locator(*f.graph);
    auto p = PlanPath(model, locator, searcher, req);
    const double t1 = Now();
    BoostDijkstraFull(*calib.graph, calib.costs, calib.start_face, &dist);
    baseline_s += Now() - t1;
    plan_s += t1 - t0;
    last = std::move(p.value());
    computed = static_cast<double>(model.faces_computed());
  }
  ReportPlan(state, f, last);
  state.counters["faces_costed"] = computed;
  const auto n = static_cast<double>(state.iterations());
  const double target_s = f.target_s * (baseline_s / n) / 7.3e-3;
  state.counters["plan_cpu_ms"] = 1e3 * plan_s / n;
  state.counters["boost_dijkstra_97k_ms"] = 1e3 * baseline_s / n;
  state.counters["target_ms"] = 1e3 * target_s;
  state.counters["of_target"] = plan_s / n / target_s;
}

// Face verdicts alone (footprint, limits) on the faces a first plan costs (those a cold A* run
// from start to goal computes, taken in face index order): the current CostModel
// against the computation it replaced (tests/common/planning/footprint_reference.hpp, which
// footprint_test checks it against within rounding), interleaved in every iteration, thread CPU
// time; verdicts that differ are counted (mismatches).
void BM_Verdicts_Speedup(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  std::vector<int32_t> order;
  {
    CostModel model(*f.graph, f.profile);
    Searcher searcher(f.graph->face_count());
    searcher.Run(model, f.start_face, f.goal_face, SearchAlgorithm::kAStar);
    for (int32_t face = 0; face < f.graph->face_count(); ++face) {
      if (model.KnownVerdict(face) != FaceVerdict::kUnknown) {
        order.push_back(face);
      }
    }
  }
  double ours_s = 0, ref_s = 0;
  int64_t mismatches = 0;
  for (auto _ : state) {
    CostModel model(*f.graph, f.profile);
    double t0 = Now();
    for (int32_t face : order) benchmark::DoNotOptimize(model.Verdict(face));
    double t1 = Now();
    ours_s += t1 - t0;
    FootprintStats st;
    t0 = Now();
    for (int32_t face : order) {
      const FaceVerdict v = reference::ComputeVerdict(*f.graph, f.profile.limits, face, &st);
      mismatches += v != model.Verdict(face) ? 1 : 0;
    }
    t1 = Now();
    ref_s += t1 - t0;
  }
  Common(state, f);
  const double n = static_cast<double>(state.iterations());
  state.counters["faces_costed"] = static_cast<double>(order.size());
  state.counters["ours_ms"] = 1e3 * ours_s / n;
  state.counters["reference_ms"] = 1e3 * ref_s / n;
  state.counters["speedup"] = ref_s / ours_s;
  state.counters["ns_per_face"] = 1e9 * ours_s / n / static_cast<double>(order.size());
  state.counters["mismatches"] = static_cast<double>(mismatches);
}

// The footprints' vertex index (built by the first footprint of a map: inside the first plan when
// planning through Planner, before the timed plan in BM_Plan_Cold, whose fixture builds it).
void BM_FootprintGrid_Build(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  size_t bytes = 0, dense = 0;
  double coarse_m = 0.0;
  for (auto _ : state) {
    FootprintGrid grid(f.graph->mesh().vertices, 0.1);
    bytes = grid.MemoryBytes();
    dense = grid.dense_cell_count();
    coarse_m = grid.sparse_cell_m();
    benchmark::DoNotOptimize(bytes);
  }
  Common(state, f);
  state.counters["vertices"] = static_cast<double>(f.graph->mesh().vertices.size());
  state.counters["dense_cells"] = static_cast<double>(dense);
  state.counters["memory_mb"] = static_cast<double>(bytes) / 1e6;
  state.counters["coarse_cell_m"] = coarse_m;
}

// The graph itself (adjacency, per-face geometry, components, FacesNear's counts) from a copy of
// the mesh.
void BM_TerrainGraph_Build(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  size_t bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    TriangleMesh mesh = f.graph->mesh();
    state.ResumeTiming();
    auto g = TerrainGraph::Build(std::move(mesh));
    bytes = g->MemoryBytes();
    benchmark::DoNotOptimize(bytes);
  }
  Common(state, f);
  state.counters["memory_mb"] = static_cast<double>(bytes) / 1e6;
}

// The face bounding-box grid (point location's fallback, the face-mode footprints) and
// ChooseSearchDirection's count over it.
void BM_FaceGrid_Build(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  size_t bytes = 0;
  for (auto _ : state) {
    FaceGrid grid(f.graph->mesh());
    bytes = grid.MemoryBytes();
    benchmark::DoNotOptimize(bytes);
  }
  Common(state, f);
  state.counters["memory_mb"] = static_cast<double>(bytes) / 1e6;
}

void BM_ChooseSearchDirection(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  const Eigen::Vector2d s = f.start.head<2>(), g = f.goal.head<2>();
  SearchDirection d = SearchDirection::kAuto;
  for (auto _ : state) {
    d = ChooseSearchDirection(*f.graph, s, g);
    benchmark::DoNotOptimize(d);
  }
  Common(state, f);
  state.SetLabel(f.name + " " + std::string(ToString(d)));
}

// The paper's example (15, 5) -> (80, 100) m with distance + slope: A* (one way, with landmarks,
// from both ends) against Dijkstra, costs cached. The landmarks are prepared before the timing
// (once per map and cost; the preparation alone took a whole iteration's time before).
void BM_PaperExample(benchmark::State& state) {
  const Fixture& f = Get(2);
  const auto algo = static_cast<SearchAlgorithm>(state.range(0));
  Searcher searcher(f.graph->face_count());
  if (algo == SearchAlgorithm::kAStarLandmarks && !f.warm->has_landmarks()) {
    state.counters["landmark_prepare_ms"] = 1e3 * searcher.PrepareLandmarks(*f.warm);
  }
  SearchResult r;
  for (auto _ : state) {
    r = searcher.Run(*f.warm, f.start_face, f.goal_face, algo);
    benchmark::DoNotOptimize(r.cost);
  }
  Common(state, f);
  state.SetLabel(f.name + " " + std::string(ToString(algo)));
  state.counters["expanded"] = static_cast<double>(r.nodes_expanded);
  state.counters["cost"] = r.cost;
}

// A cold A* search (fresh cost model) grown from each end and as auto chooses
// (ChooseSearchDirection): faces costed and thread CPU time, same optimal cost every way.
void BM_SearchDirection(benchmark::State& state) {
  const Fixture& f = Get(static_cast<int>(state.range(0)));
  const auto direction = static_cast<SearchDirection>(state.range(1));
  const auto algorithm = static_cast<SearchAlgorithm>(state.range(2));
  Searcher searcher(f.graph->face_count());
  SearchResult r;
  int64_t costed = 0;
  double cpu_s = 0;
  for (auto _ : state) {
    const double t0 = Now();
    CostModel model(*f.graph, f.profile);
    r = searcher.Run(model, f.start_face, f.goal_face, algorithm, direction);
    cpu_s += Now() - t0;
    costed = model.faces_computed();
  }
  Common(state, f);
  state.SetLabel(f.name + " " + std::string(ToString(algorithm)) + " " +
                 std::string(ToString(direction)) + " -> " + std::string(ToString(r.direction)));
  state.counters["cpu_ms"] = 1e3 * cpu_s / static_cast<double>(state.iterations());
  state.counters["expanded"] = static_cast<double>(r.nodes_expanded);
  state.counters["faces_costed"] = static_cast<double>(costed);
  state.counters["cost"] = r.cost;
}

BENCHMARK(BM_AStar_Ours)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AStar_BoostCsr)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Dijkstra_Ours)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Dijkstra_BoostCsr)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DijkstraFull_Ours)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DijkstraFull_BoostCsr)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Speedup_AStar)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Speedup_Dijkstra)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Speedup_DijkstraFull)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Locate_BuildAndTwoQueries)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Locate_Query)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Locate_CgalAabbBuild)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Locate_CgalAabbQuery)->Arg(0)->Arg(3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Plan_Warm)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Plan_Cold)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SearchDirection)
    ->ArgsProduct({{0, 3, 1, 2},
                   {static_cast<int>(SearchDirection::kForward),
                    static_cast<int>(SearchDirection::kReverse),
                    static_cast<int>(SearchDirection::kAuto)},
                   {static_cast<int>(SearchAlgorithm::kAStar)}})
    ->ArgsProduct({{0, 3, 1, 2},
                   {static_cast<int>(SearchDirection::kAuto)},
                   {static_cast<int>(SearchAlgorithm::kBidirectionalAStar)}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Verdicts_Speedup)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FootprintGrid_Build)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TerrainGraph_Build)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FaceGrid_Build)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ChooseSearchDirection)->Arg(0)->Arg(3)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperExample)
    ->Arg(static_cast<int>(SearchAlgorithm::kDijkstra))
    ->Arg(static_cast<int>(SearchAlgorithm::kAStar))
    ->Arg(static_cast<int>(SearchAlgorithm::kAStarLandmarks))
    ->Arg(static_cast<int>(SearchAlgorithm::kBidirectionalAStar))
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace terramesh::planning

BENCHMARK_MAIN();
