// Dijkstra and A* (ours and Boost's) against a brute-force Bellman-Ford on random irregular
// meshes with impassable faces; admissibility and consistency of the heuristic; lazy caching.
#include "common/planning/search.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "tests/common/planning/test_meshes.hpp"

namespace terramesh::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Bellman-Ford over the undirected edge list: the reference optimal costs from `start`.
std::vector<double> BellmanFord(const TerrainGraph& g, const std::vector<float>& cost,
                                int32_t start) {
  std::vector<double> d(static_cast<size_t>(g.face_count()), kInf);
  d[static_cast<size_t>(start)] = 0.0;
  for (int32_t round = 0; round < g.face_count(); ++round) {
    bool changed = false;
    for (int32_t e = 0; e < g.edge_count(); ++e) {
      const double c = cost[static_cast<size_t>(e)];
      if (c == kInf) continue;
      const auto a = static_cast<size_t>(g.edge(e).face_a),
                 b = static_cast<size_t>(g.edge(e).face_b);
      if (d[a] + c < d[b]) d[b] = d[a] + c, changed = true;
      if (d[b] + c < d[a]) d[a] = d[b] + c, changed = true;
    }
    if (!changed) break;
  }
  return d;
}

double PathCost(const TerrainGraph& g, const std::vector<float>& cost,
                const std::vector<int32_t>& faces) {
  double sum = 0.0;
  for (size_t i = 1; i < faces.size(); ++i) {
    const int32_t e = g.EdgeBetween(faces[i - 1], faces[i]);
    EXPECT_GE(e, 0) << "consecutive path faces " << faces[i - 1] << ", " << faces[i]
                    << " are not adjacent";
    if (e < 0) return kInf;
    sum += cost[static_cast<size_t>(e)];
  }
  return sum;
}

const char* const kProfiles[] = {
    "distance:footprint_radius_m=0,max_slope_deg=30",
    "distance_slope:slope_weight=4,footprint_radius_m=0,max_slope_deg=35",
    "weighted:w_distance=1,w_slope=2,w_triangle_slope=1.5,w_altitude=0.3,footprint_radius_m=0,"
    "max_slope_deg=40",
    "triangle_slope:footprint_radius_m=0,max_slope_deg=40",
    "slope:footprint_radius_m=0,max_slope_deg=45",
    "roughness:footprint_radius_m=1.5,max_slope_deg=40,max_step_m=10",
};

TEST(Search, AllAlgorithmsMatchBellmanFordOnRandomMeshes) {
  int reachable = 0, unreachable = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    auto graph = TerrainGraph::Build(test::RandomMesh(11, 9, 1.0, 0.35, 0.1, seed));
    ASSERT_TRUE(graph.ok());
    for (const char* spec : kProfiles) {
      auto profile = ParseCostProfile(spec);
      ASSERT_TRUE(profile.ok()) << profile.error().ToString();
      CostModel model(*graph, *profile);
      const std::vector<float> cost = model.AllEdgeCosts();
      Searcher searcher(graph->face_count());
      std::mt19937_64 rng(seed * 31);
      std::uniform_int_distribution<int32_t> pick(0, graph->face_count() - 1);
      for (int q = 0; q < 6; ++q) {
        const int32_t s = pick(rng), t = pick(rng);
        const std::vector<double> ref = BellmanFord(*graph, cost, s);
        const double want = ref[static_cast<size_t>(t)];
        for (auto algo : {SearchAlgorithm::kDijkstra, SearchAlgorithm::kAStar,
                          SearchAlgorithm::kBoostDijkstra, SearchAlgorithm::kBoostAStar,
                          SearchAlgorithm::kAStarLandmarks, SearchAlgorithm::kBidirectionalAStar}) {
          for (auto dir : {SearchDirection::kForward, SearchDirection::kReverse}) {
            const SearchResult r = searcher.Run(model, s, t, algo, dir);
            SCOPED_TRACE(std::string(spec) + " " + std::string(ToString(algo)) + " " +
                         std::string(ToString(dir)) + " seed " + std::to_string(seed) + " " +
                         std::to_string(s) + "->" + std::to_string(t));
            if (want == kInf) {
              EXPECT_FALSE(r.reached);
              continue;
            }
            ASSERT_TRUE(r.reached);
            EXPECT_EQ(r.direction,
                      algo == SearchAlgorithm::kBidirectionalAStar ? SearchDirection::kBoth : dir);
            EXPECT_NEAR(r.cost, want, 1e-9 * (1.0 + want));
            ASSERT_FALSE(r.faces.empty());
            EXPECT_EQ(r.faces.front(), s);
            EXPECT_EQ(r.faces.back(), t);
            EXPECT_NEAR(PathCost(*graph, cost, r.faces), want, 1e-9 * (1.0 + want));
            EXPECT_GT(r.nodes_expanded, 0);
          }
        }
        int64_t expanded = 0;
        std::vector<int32_t> path;
        const double boost =
            BoostAStar(*graph, cost, s, t, model.h_distance(), model.h_climb(), &expanded, &path);
        if (want == kInf) {
          EXPECT_EQ(boost, kInf);
          ++unreachable;
        } else {
          EXPECT_NEAR(boost, want, 1e-9 * (1.0 + want));
          ++reachable;
        }
      }
    }
  }
  // The limits leave both kinds of query in the sample.
  EXPECT_GT(reachable, 100);
  EXPECT_GT(unreachable, 5);
}

// The searcher's per-face states are bytes, cleared every 126 searches: one searcher reused for
// 400 searches (every algorithm, so both of the bidirectional search's sides wrap too) still
// finds every optimal cost and every unreachable goal.
TEST(Search, OneSearcherStaysExactOverManySearches) {
  auto graph = TerrainGraph::Build(test::RandomMesh(11, 9, 1.0, 0.35, 0.1, 7));
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile(kProfiles[1]));
  const std::vector<float> cost = model.AllEdgeCosts();
  Searcher searcher(graph->face_count());
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int32_t> pick(0, graph->face_count() - 1);
  const SearchAlgorithm algos[] = {SearchAlgorithm::kDijkstra, SearchAlgorithm::kAStar,
                                   SearchAlgorithm::kBidirectionalAStar};
  int reachable = 0, unreachable = 0;
  for (int q = 0; q < 400; ++q) {
    const int32_t s = pick(rng), t = pick(rng);
    const double want = BellmanFord(*graph, cost, s)[static_cast<size_t>(t)];
    const SearchResult r = searcher.Run(model, s, t, algos[q % 3]);
    SCOPED_TRACE("search " + std::to_string(q) + " " + std::string(ToString(algos[q % 3])));
    if (want == kInf) {
      EXPECT_FALSE(r.reached);
      ++unreachable;
    } else {
      ASSERT_TRUE(r.reached);
      EXPECT_NEAR(r.cost, want, 1e-9 * (1.0 + want));
      EXPECT_NEAR(PathCost(*graph, cost, r.faces), want, 1e-9 * (1.0 + want));
      ++reachable;
    }
  }
  EXPECT_GT(reachable, 200);
  EXPECT_GT(unreachable, 0);
}

// On a regular grid every move costs about the same, so Dijkstra's bands (RadixHeap::clear with
// CostModel::MinMoveCost) hold many faces at once, among them faces with two entries: the costs
// must still be Bellman-Ford's, to every face, for a flat and a hilly grid.
TEST(Search, DijkstraBandsStayExactOnRegularGrids) {
  for (double amp : {0.0, 0.4}) {
    auto graph = TerrainGraph::Build(test::GridMesh(
        30, 24, 0.5, [amp](double x, double y) { return amp * std::sin(0.7 * x) * std::cos(y); }));
    ASSERT_TRUE(graph.ok());
    CostModel model(*graph, *ParseCostProfile("distance_slope:footprint_radius_m=0"));
    ASSERT_GT(model.MinMoveCost(), 0.1);  // the bands are wide
    const std::vector<float> cost = model.AllEdgeCosts();
    Searcher searcher(graph->face_count());
    for (int32_t s : {0, 400, graph->face_count() - 1}) {
      const std::vector<double> ref = BellmanFord(*graph, cost, s);
      std::vector<double> ours;
      searcher.FullDijkstra(model, s, &ours);
      for (size_t f = 0; f < ref.size(); ++f) {
        ASSERT_NEAR(ours[f], ref[f], 1e-9 * (1.0 + ref[f])) << "amp " << amp << " face " << f;
      }
      for (int32_t t : {17, 555, graph->face_count() / 2}) {
        const SearchResult r = searcher.Run(model, s, t, SearchAlgorithm::kDijkstra);
        ASSERT_TRUE(r.reached);
        EXPECT_NEAR(r.cost, ref[static_cast<size_t>(t)], 1e-9 * (1.0 + r.cost));
        EXPECT_NEAR(PathCost(*graph, cost, r.faces), r.cost, 1e-9 * (1.0 + r.cost));
      }
    }
  }
}

TEST(Search, FullDijkstraMatchesBoostEverywhere) {
  auto graph = TerrainGraph::Build(test::RandomMesh(25, 20, 0.5, 0.12, 0.1, 99));
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile("distance_slope:footprint_radius_m=0"));
  Searcher searcher(graph->face_count());
  int32_t start = 17;
  while (!model.Passable(start)) ++start;
  std::vector<double> ours, boost;
  searcher.FullDijkstra(model, start, &ours);
  BoostDijkstraFull(*graph, model.AllEdgeCosts(), start, &boost);
  ASSERT_EQ(ours.size(), boost.size());
  int finite = 0;
  for (size_t f = 0; f < ours.size(); ++f) {
    if (boost[f] == kInf) {
      EXPECT_EQ(ours[f], kInf) << f;
    } else {
      ++finite;
      EXPECT_NEAR(ours[f], boost[f], 1e-9 * (1.0 + boost[f])) << f;
    }
  }
  EXPECT_GT(finite, graph->face_count() / 2);
}

TEST(Search, HeuristicIsAdmissibleAndConsistentForEveryProfile) {
  auto graph = TerrainGraph::Build(test::RandomMesh(15, 15, 1.0, 0.6, 0.1, 5));
  ASSERT_TRUE(graph.ok());
  for (const char* spec : kProfiles) {
    CostModel model(*graph, *ParseCostProfile(spec));
    Searcher searcher(graph->face_count());
    const int32_t goal = graph->face_count() / 2 + 3;
    const Eigen::Vector3d gc = graph->Centroid(goal);
    std::vector<double> to_goal;
    searcher.FullDijkstra(model, goal, &to_goal);  // undirected: costs to the goal
    for (int32_t f = 0; f < graph->face_count(); ++f) {
      if (to_goal[static_cast<size_t>(f)] < kInf) {
        EXPECT_LE(model.Heuristic(f, gc), to_goal[static_cast<size_t>(f)] + 1e-9) << spec << f;
      }
    }
    for (int32_t e = 0; e < graph->edge_count(); ++e) {
      const double c = model.EdgeCost(e);
      if (c == kInf) continue;
      const int32_t a = graph->edge(e).face_a, b = graph->edge(e).face_b;
      EXPECT_LE(model.Heuristic(a, gc), c + model.Heuristic(b, gc) + 1e-9) << spec << e;
      EXPECT_LE(model.Heuristic(b, gc), c + model.Heuristic(a, gc) + 1e-9) << spec << e;
    }
  }
}

TEST(Search, LandmarkBoundIsAdmissibleAndTighterThanTheGeometricOne) {
  auto graph = TerrainGraph::Build(test::RandomMesh(30, 30, 1.0, 0.3, 0.1, 8));
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile("distance_slope:footprint_radius_m=0"));
  Searcher searcher(graph->face_count());
  searcher.PrepareLandmarks(model, 8);
  ASSERT_EQ(model.landmark_faces().size(), 8u);
  int tighter = 0, checked = 0;
  for (int32_t goal : {5, graph->face_count() / 2, graph->face_count() - 7}) {
    if (!model.Passable(goal)) continue;
    std::vector<double> to_goal;
    searcher.FullDijkstra(model, goal, &to_goal);
    const double* row = model.LandmarkRow(goal);
    for (int32_t f = 0; f < graph->face_count(); ++f) {
      if (to_goal[static_cast<size_t>(f)] == kInf) continue;
      const double bound = model.LandmarkBound(f, row);
      EXPECT_LE(bound, to_goal[static_cast<size_t>(f)] * (1 + 1e-12) + 1e-12) << f;
      ++checked;
      tighter += bound > model.Heuristic(f, graph->Centroid(goal)) ? 1 : 0;
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(tighter, checked / 2);
}

TEST(Search, AStarExpandsNoMoreThanDijkstra) {
  auto graph = TerrainGraph::Build(test::RandomMesh(40, 40, 0.5, 0.1, 0.1, 3));
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile("distance_slope:footprint_radius_m=0"));
  Searcher searcher(graph->face_count());
  const SearchResult d =
      searcher.Run(model, 0, graph->face_count() - 1, SearchAlgorithm::kDijkstra);
  const SearchResult a = searcher.Run(model, 0, graph->face_count() - 1, SearchAlgorithm::kAStar);
  ASSERT_TRUE(d.reached && a.reached);
  EXPECT_NEAR(a.cost, d.cost, 1e-9 * d.cost);
  EXPECT_LE(a.nodes_expanded, d.nodes_expanded);
  // Corner to corner, so A* gains little; a query across the middle is where it shines.
  const int32_t mid = graph->face_count() / 2;
  const SearchResult d2 = searcher.Run(model, mid, mid + 20, SearchAlgorithm::kDijkstra);
  const SearchResult a2 = searcher.Run(model, mid, mid + 20, SearchAlgorithm::kAStar);
  EXPECT_LT(3 * a2.nodes_expanded, d2.nodes_expanded);
  const SearchResult l =
      searcher.Run(model, 0, graph->face_count() - 1, SearchAlgorithm::kAStarLandmarks);
  EXPECT_NEAR(l.cost, d.cost, 1e-9 * d.cost);
  EXPECT_LT(l.nodes_expanded, a.nodes_expanded);
  // Grown from both ends: the same cost, fewer faces than Dijkstra; the path still runs start ->
  // goal through adjacent faces.
  const SearchResult b =
      searcher.Run(model, 0, graph->face_count() - 1, SearchAlgorithm::kBidirectionalAStar);
  ASSERT_TRUE(b.reached);
  EXPECT_NEAR(b.cost, d.cost, 1e-9 * d.cost);
  EXPECT_LT(b.nodes_expanded, d.nodes_expanded);
  EXPECT_EQ(b.faces.front(), 0);
  EXPECT_EQ(b.faces.back(), graph->face_count() - 1);
  for (size_t i = 1; i < b.faces.size(); ++i) {
    EXPECT_GE(graph->EdgeBetween(b.faces[i - 1], b.faces[i]), 0);
  }
}

TEST(Search, StartOnTheGoalIsAOneFacePathOfCostZero) {
  auto graph = TerrainGraph::Build(test::RandomMesh(12, 10, 0.5, 0.1, 0.1, 8));
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile("distance_slope:footprint_radius_m=0"));
  Searcher searcher(graph->face_count());
  int32_t f = graph->face_count() / 2;
  while (!model.Passable(f)) ++f;
  for (auto algo : {SearchAlgorithm::kDijkstra, SearchAlgorithm::kAStar,
                    SearchAlgorithm::kAStarLandmarks, SearchAlgorithm::kBidirectionalAStar}) {
    SCOPED_TRACE(std::string(ToString(algo)));
    const SearchResult r = searcher.Run(model, f, f, algo, SearchDirection::kAuto);
    ASSERT_TRUE(r.reached);
    EXPECT_EQ(r.cost, 0.0);
    EXPECT_EQ(r.faces, std::vector<int32_t>{f});
  }
}

TEST(Search, CostsAreComputedLazilyAndCachedOnce) {
  auto graph = TerrainGraph::Build(test::RandomMesh(40, 40, 0.5, 0.1, 0.1, 4));
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile("distance_slope"));
  Searcher searcher(graph->face_count());
  const int32_t mid = graph->face_count() / 2;
  const SearchResult first = searcher.Run(model, mid, mid + 40, SearchAlgorithm::kAStar);
  ASSERT_TRUE(first.reached);
  EXPECT_GT(first.costs_computed, 0);
  EXPECT_LT(first.costs_computed, graph->edge_count() / 4);  // only what the search touched
  EXPECT_EQ(model.edges_computed(), first.costs_computed);
  const SearchResult again = searcher.Run(model, mid, mid + 40, SearchAlgorithm::kAStar);
  EXPECT_EQ(again.costs_computed, 0);
  EXPECT_EQ(again.cost, first.cost);
  EXPECT_EQ(again.faces, first.faces);
}

TEST(Search, UnreachableGoalReportsTheClosestSettledFace) {
  // A ridge of 60-degree faces across the middle of a flat grid cuts it in two.
  auto mesh = test::GridMesh(21, 11, 1.0,
                             [](double x, double) { return (x > 9.5 && x < 10.5) ? 5.0 : 0.0; });
  auto graph = TerrainGraph::Build(mesh);
  ASSERT_TRUE(graph.ok());
  CostModel model(*graph, *ParseCostProfile("distance:footprint_radius_m=0"));
  Searcher searcher(graph->face_count());
  const int32_t start = 0, goal = graph->face_count() - 1;  // opposite sides
  std::vector<double> from_start;
  searcher.FullDijkstra(model, start, &from_start);
  ASSERT_EQ(from_start[static_cast<size_t>(goal)], kInf);
  double best = kInf;
  for (int32_t f = 0; f < graph->face_count(); ++f) {
    if (from_start[static_cast<size_t>(f)] < kInf) {
      best = std::min(best, (graph->Centroid(f) - graph->Centroid(goal)).norm());
    }
  }
  for (auto algo : {SearchAlgorithm::kDijkstra, SearchAlgorithm::kAStar,
                    SearchAlgorithm::kBidirectionalAStar}) {
    // Searched from the goal (or from both ends), the failure is searched again from the start: the
    // closest face is still the start's side's.
    for (auto dir : {SearchDirection::kForward, SearchDirection::kReverse}) {
      SCOPED_TRACE(std::string(ToString(algo)) + " " + std::string(ToString(dir)));
      const SearchResult r = searcher.Run(model, start, goal, algo, dir);
      EXPECT_FALSE(r.reached);
      EXPECT_NEAR(r.closest_distance_m, best, 1e-12);
      EXPECT_LT(graph->Centroid(r.closest_face).x(), 10.0);
    }
  }
}

// A strip whose columns crowd towards x = 0 (spacing growing as the square of the column index,
// as a scan's points thin out from its scanner): the search grows from the sparse end, at the
// same optimal cost, for fewer faces costed.
TEST(Search, AutoDirectionGrowsTheSearchFromTheSparserEnd) {
  constexpr int32_t kCols = 120, kRows = 30;
  constexpr double kLength = 40.0, kWidth = 10.0;
  TriangleMesh mesh;
  for (int32_t j = 0; j < kRows; ++j) {
    for (int32_t i = 0; i < kCols; ++i) {
      const double u = static_cast<double>(i) / (kCols - 1);
      const double x = kLength * u * u, y = kWidth * j / (kRows - 1);
      mesh.vertices.emplace_back(x, y, 0.3 * std::sin(0.7 * x) * std::cos(0.9 * y));
    }
  }
  for (int32_t j = 0; j + 1 < kRows; ++j) {
    for (int32_t i = 0; i + 1 < kCols; ++i) {
      const int32_t a = j * kCols + i, b = a + 1, c = a + kCols + 1, d = a + kCols;
      mesh.faces.push_back({a, b, c});
      mesh.faces.push_back({a, c, d});
    }
  }
  auto graph = TerrainGraph::Build(mesh);
  ASSERT_TRUE(graph.ok());
  const Eigen::Vector2d dense(2.0, 5.0), sparse(38.0, 5.0);
  EXPECT_EQ(ChooseSearchDirection(*graph, dense, sparse), SearchDirection::kReverse);
  EXPECT_EQ(ChooseSearchDirection(*graph, sparse, dense), SearchDirection::kForward);
  auto face_at = [&](const Eigen::Vector2d& p) {
    int32_t best = 0;
    for (int32_t f = 1; f < graph->face_count(); ++f) {
      if ((graph->Centroid(f).head<2>() - p).squaredNorm() <
          (graph->Centroid(best).head<2>() - p).squaredNorm()) {
        best = f;
      }
    }
    return best;
  };
  const int32_t s = face_at(dense), t = face_at(sparse);
  const CostProfile profile = *ParseCostProfile("distance_slope:footprint_radius_m=0");
  Searcher searcher(graph->face_count());
  auto run = [&](SearchDirection d) {
    CostModel model(*graph, profile);
    SearchResult r = searcher.Run(model, s, t, SearchAlgorithm::kAStar, d);
    r.costs_computed = model.faces_computed();
    return r;
  };
  const SearchResult forward = run(SearchDirection::kForward);
  const SearchResult reverse = run(SearchDirection::kReverse);
  const SearchResult automatic = run(SearchDirection::kAuto);
  ASSERT_TRUE(forward.reached && reverse.reached && automatic.reached);
  EXPECT_EQ(automatic.direction, SearchDirection::kReverse);
  EXPECT_NEAR(reverse.cost, forward.cost, 1e-9 * forward.cost);
  EXPECT_EQ(automatic.cost, reverse.cost);
  EXPECT_EQ(reverse.faces.front(), s);
  EXPECT_EQ(reverse.faces.back(), t);
  EXPECT_LT(reverse.nodes_expanded, forward.nodes_expanded);
  EXPECT_LT(reverse.costs_computed, forward.costs_computed);
}

TEST(Search, ParsesAlgorithmNames) {
  EXPECT_EQ(*ParseSearchAlgorithm("astar"), SearchAlgorithm::kAStar);
  EXPECT_EQ(*ParseSearchAlgorithm("boost_dijkstra"), SearchAlgorithm::kBoostDijkstra);
  auto bad = ParseSearchAlgorithm("bfs");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("dijkstra, astar"), std::string::npos);
  EXPECT_EQ(*ParseSearchDirection("reverse"), SearchDirection::kReverse);
  auto bad_direction = ParseSearchDirection("backwards");
  ASSERT_FALSE(bad_direction.ok());
  EXPECT_NE(bad_direction.error().message.find("auto, forward, reverse"), std::string::npos);
}

}  // namespace
}  // namespace terramesh::planning
