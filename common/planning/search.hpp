// Shortest paths on the triangle graph (seed §4 step 2): Dijkstra, as in the paper, and A* with
// the admissible, consistent heuristic of CostModel::Heuristic, both reading BGL's CSR arrays
// directly with a radix heap and lazily computed edge costs read per CSR slot; and the same two
// searches run by Boost's own dijkstra_shortest_paths / astar_search, the reference and the
// benchmark baseline. All four return the optimal cost. docs/planning.md §Search.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "common/core/error.hpp"
#include "common/planning/cost_model.hpp"
#include "common/planning/radix_heap.hpp"

namespace terramesh::planning {

// kAStarLandmarks: A* whose heuristic is the larger of CostModel::Heuristic and the ALT landmark
// bound (PrepareLandmarks, done on first use by the planner). kBidirectionalAStar: A* grown from
// both ends at once with the average potentials of Ikeda et al. (1994) (Searcher::Run).
enum class SearchAlgorithm {
  kDijkstra,
  kAStar,
  kBoostDijkstra,
  kBoostAStar,
  kAStarLandmarks,
  kBidirectionalAStar
};
std::string_view ToString(SearchAlgorithm a);  // "dijkstra", "astar", ..., "astar_bidir"
Result<SearchAlgorithm> ParseSearchAlgorithm(std::string_view name);

// Which end a search grows from. The optimal cost is the same either way (the graph is undirected
// and a move costs the same both ways), the faces it explores are not: with a heuristic well under
// the true cost (slopes cost more than distance) A* explores a wide region around the face it
// starts from, so it is cheapest started from the end where the mesh is sparser. A rover plans
// from where it scanned, the densest part of its mesh (points thin out as 1/range^2): searching
// from the goal there costs 4-5x fewer faces (docs/planning.md §Search direction).
// kAuto: ChooseSearchDirection. kBoth is reported, never asked for: the bidirectional search.
enum class SearchDirection { kAuto, kForward, kReverse, kBoth };
std::string_view ToString(SearchDirection d);  // "auto", "forward", "reverse", "both"
Result<SearchDirection> ParseSearchDirection(std::string_view name);

// kAuto's rule: kReverse (grow the search from the goal) when the mesh holds fewer faces in the
// square of half-side D/2 around the goal than in the one around the start (D: the plan-view
// distance between them; TerrainGraph::FacesNear, O(1)), else kForward.
SearchDirection ChooseSearchDirection(const TerrainGraph& graph, const Eigen::Vector2d& start,
                                      const Eigen::Vector2d& goal);

struct SearchResult {
  // The one searched: forward, reverse, or both (kBidirectionalAStar).
  SearchDirection direction = SearchDirection::kForward;
  bool reached = false;
  std::vector<int32_t> faces;  // start .. goal when reached
  double cost = 0.0;           // sum of the edge costs along `faces`
  int64_t nodes_expanded = 0;  // faces taken off the queue and settled
  int64_t edges_relaxed = 0;   // edge costs read
  int64_t costs_computed = 0;  // of which computed (not cached) during this search
  // When not reached: the settled face nearest the goal centre and that distance (3-D).
  int32_t closest_face = -1;
  double closest_distance_m = 0.0;
  double time_s = 0.0;
};

// Reusable search workspace for one graph size: a second search does not clear O(F) arrays.
class Searcher {
 public:
  explicit Searcher(int32_t face_count);

  // Optimal path from face start to face goal under model's costs, searched from start (from
  // both ends for kBidirectionalAStar, which searches an unreachable goal again from the start
  // for closest_face).
  SearchResult Run(CostModel& model, int32_t start, int32_t goal, SearchAlgorithm algorithm);
  // The same path (faces start .. goal), searched in the given direction (kAuto: chosen by
  // ChooseSearchDirection from the faces' centres; kBidirectionalAStar grows from both ends
  // whatever is asked). A goal the reverse or bidirectional search cannot reach is searched
  // again forward, so that closest_face is the face nearest the goal reachable from the start;
  // its counts are then the two searches' sums.
  SearchResult Run(CostModel& model, int32_t start, int32_t goal, SearchAlgorithm algorithm,
                   SearchDirection direction);

  // Single-source Dijkstra to every face (no early exit); dist[f] = +inf where unreachable.
  // Returns the faces settled.
  int64_t FullDijkstra(CostModel& model, int32_t start, std::vector<double>* dist);

  size_t MemoryBytes() const;

  // Chooses `count` landmarks and computes their exact costs to every face (count full Dijkstra
  // runs) into model (CostModel::SetLandmarks). Landmarks: in each of `count` sectors around the
  // centre of the largest component, its passable face farthest from the centre. Returns the
  // time taken, s.
  double PrepareLandmarks(CostModel& model, int32_t count = 8);

 private:
  // One side's per-face arrays: the cost so far and the face it was reached from (valid where the
  // face's state says discovered or settled).
  struct Nodes {
    double* g;
    int32_t* parent;
  };
  SearchResult Search(CostModel& model, int32_t start, int32_t goal, bool astar, bool landmarks);
  template <bool kAStar, bool kLandmarks, bool kFlat>
  void Loop(CostModel& model, int32_t start, int32_t goal, SearchResult* out);
  SearchResult SearchBidirectional(CostModel& model, int32_t start, int32_t goal);
  template <bool kFlat>
  int32_t LoopBidirectional(CostModel& model, int32_t start, int32_t goal, SearchResult* out);
  void NextStamp();

  std::vector<double> g_, g_rev_;  // _rev: the bidirectional search's side grown from the goal
  std::vector<int32_t> parent_, parent_rev_;
  // Each face's state in this search, one byte a face apart from its cost, so that the tests the
  // loops make most — is this face settled? — read an array that stays in cache (a twelfth of
  // the size of the costs and parents): == open_stamp_ discovered, == open_stamp_ + 1 settled,
  // anything else not reached this search (its cost is then stale). NextStamp clears it every 126
  // searches.
  std::vector<uint8_t> state_, state_rev_;
  RadixHeap heap_, heap_rev_;
  uint8_t open_stamp_ = 0;
};

// The Boost Graph Library searches on the graph's CSR with one precomputed cost per undirected
// edge (+inf = impassable): the baselines of the benchmarks. h_distance / h_climb are the
// heuristic's weights (CostModel::Heuristic). Return the optimal cost (+inf when unreachable).
double BoostAStar(const TerrainGraph& graph, const std::vector<float>& edge_costs, int32_t start,
                  int32_t goal, double h_distance, double h_climb, int64_t* nodes_expanded,
                  std::vector<int32_t>* path);
double BoostDijkstra(const TerrainGraph& graph, const std::vector<float>& edge_costs, int32_t start,
                     int32_t goal, int64_t* nodes_expanded, std::vector<int32_t>* path);
void BoostDijkstraFull(const TerrainGraph& graph, const std::vector<float>& edge_costs,
                       int32_t start, std::vector<double>* dist);

// Boost's searches over the lazy CostModel (SearchAlgorithm::kBoost*), used by Searcher::Run.
SearchResult BoostSearch(CostModel& model, int32_t start, int32_t goal, bool astar);

}  // namespace terramesh::planning
