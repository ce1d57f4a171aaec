#include "common/planning/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

namespace terramesh::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Lowers face v's node to cost g through parent when v is not yet reached this search (its state
// is not open; the callers skip settled faces) or g beats its cost; false when it does not (the
// move is no improvement).
template <class NodesT>
bool Lower(const NodesT& nodes, uint8_t* state, int32_t v, double g, int32_t parent, uint8_t open) {
  if (state[v] != open) {
    state[v] = open;
  } else if (!(g < nodes.g[v])) {
    return false;
  }
  nodes.g[v] = g;
  nodes.parent[v] = parent;
  return true;
}

// Makes face f the origin of a search side: cost 0, no parent, discovered.
template <class NodesT>
void Seed(const NodesT& nodes, uint8_t* state, int32_t f, uint8_t open) {
  nodes.g[f] = 0.0;
  nodes.parent[f] = -1;
  state[f] = open;
}

// Adds from's counts and time to *into (a search run again after another failed).
void AddCounts(const SearchResult& from, SearchResult* into) {
  into->nodes_expanded += from.nodes_expanded;
  into->edges_relaxed += from.edges_relaxed;
  into->costs_computed += from.costs_computed;
  into->time_s += from.time_s;
}

// One expansion of face u: relax(v, cost) for every neighbour v not settled on this side
// (settled(v)) whose move is passable, the cost read from the flat record (computed and cached on
// first use) or the CSR slot; counts the moves read in *relaxed. On the flat records it first
// prefetches what reading and costing the moves will touch: prefetch(v) for the caller's own
// per-face records, and the faces' footprint data for moves not costed yet.
template <bool kFlat, class Settled, class Prefetch, class Relax>
void ExpandFace(CostModel& model, int32_t u, int64_t* relaxed, Settled&& settled,
                Prefetch&& prefetch, Relax&& relax) {
  if constexpr (kFlat) {
    const CostModel::FlatFace& ff = model.flat_faces()[u];
    const CostModel::FlatFace* flat = model.flat_faces();
    for (int k = 0; k < 3; ++k) {
      if (ff.neighbor[k] < 0) continue;
      prefetch(ff.neighbor[k]);
      // Costing the move writes the neighbour's record too.
      if (std::isnan(ff.cost[k])) __builtin_prefetch(&flat[ff.neighbor[k]], 1);
    }
    // The moves not costed yet: overlap the cache misses of their faces' verdicts.
    for (int k = 0; k < 3; ++k) {
      if (ff.neighbor[k] >= 0 && std::isnan(ff.cost[k])) model.PrefetchVerdict(ff.neighbor[k]);
    }
    for (int k = 0; k < 3; ++k) {
      const int32_t v = ff.neighbor[k];
      if (v < 0 || settled(v)) continue;
      ++*relaxed;
      const float c = std::isnan(ff.cost[k]) ? model.FlatCost(u, k) : ff.cost[k];
      if (c != CostModel::kImpassable) relax(v, c);
    }
  } else {
    const uint32_t* row = model.graph().row_start();
    const uint32_t* col = model.graph().column();
    for (uint32_t s = row[u]; s < row[u + 1]; ++s) {
      const auto v = static_cast<int32_t>(col[s]);
      if (settled(v)) continue;
      ++*relaxed;
      const float c = model.SlotCost(s);
      if (c != CostModel::kImpassable) relax(v, c);
    }
  }
}

}  // namespace

std::string_view ToString(SearchAlgorithm a) {
  switch (a) {
    case SearchAlgorithm::kDijkstra:
      return "dijkstra";
    case SearchAlgorithm::kAStar:
      return "astar";
    case SearchAlgorithm::kBoostDijkstra:
      return "boost_dijkstra";
    case SearchAlgorithm::kBoostAStar:
      return "boost_astar";
    case SearchAlgorithm::kAStarLandmarks:
      return "astar_alt";
    case SearchAlgorithm::kBidirectionalAStar:
      return "astar_bidir";
  }
  return "?";
}

Result<SearchAlgorithm> ParseSearchAlgorithm(std::string_view name) {
  for (auto a : {SearchAlgorithm::kDijkstra, SearchAlgorithm::kAStar,
                 SearchAlgorithm::kBoostDijkstra, SearchAlgorithm::kBoostAStar,
                 SearchAlgorithm::kAStarLandmarks, SearchAlgorithm::kBidirectionalAStar}) {
    if (name == ToString(a)) return a;
  }
  return InvalidArgument(
      "unknown search algorithm '" + std::string(name) +
      "'; available: dijkstra, astar, boost_dijkstra, boost_astar, astar_alt, astar_bidir");
}

std::string_view ToString(SearchDirection d) {
  switch (d) {
    case SearchDirection::kAuto:
      return "auto";
    case SearchDirection::kForward:
      return "forward";
    case SearchDirection::kReverse:
      return "reverse";
    case SearchDirection::kBoth:
      return "both";
  }
  return "?";
}

Result<SearchDirection> ParseSearchDirection(std::string_view name) {
  for (auto d : {SearchDirection::kAuto, SearchDirection::kForward, SearchDirection::kReverse}) {
    if (name == ToString(d)) return d;
  }
  return InvalidArgument("unknown search direction '" + std::string(name) +
                         "'; available: auto, forward, reverse");
}

SearchDirection ChooseSearchDirection(const TerrainGraph& graph, const Eigen::Vector2d& start,
                                      const Eigen::Vector2d& goal) {
  const double h = 0.5 * (goal - start).norm();
  auto around = [&](const Eigen::Vector2d& p) {
    return graph.FacesNear(p.x() - h, p.y() - h, p.x() + h, p.y() + h);
  };
  return around(goal) < around(start) ? SearchDirection::kReverse : SearchDirection::kForward;
}

Searcher::Searcher(int32_t face_count)
    : g_(static_cast<size_t>(face_count), kInf),
      parent_(static_cast<size_t>(face_count), -1),
      state_(static_cast<size_t>(face_count), 0) {}

size_t Searcher::MemoryBytes() const {
  return (g_.capacity() + g_rev_.capacity()) * sizeof(double) +
         (parent_.capacity() + parent_rev_.capacity()) * sizeof(int32_t) + state_.capacity() +
         state_rev_.capacity() + heap_.MemoryBytes() + heap_rev_.MemoryBytes();
}

void Searcher::NextStamp() {
  // The byte states run out of fresh values after 126 searches: clear them and start again.
  if (open_stamp_ >= 252) {
    std::fill(state_.begin(), state_.end(), uint8_t{0});
    std::fill(state_rev_.begin(), state_rev_.end(), uint8_t{0});
    open_stamp_ = 0;
  }
  open_stamp_ = static_cast<uint8_t>(open_stamp_ + 2);
}

SearchResult Searcher::Run(CostModel& model, int32_t start, int32_t goal,
                           SearchAlgorithm algorithm) {
  TM_CHECK(static_cast<size_t>(model.graph().face_count()) == g_.size())
      << "Searcher sized for " << g_.size() << " faces, graph has " << model.graph().face_count();
  TM_CHECK(start >= 0 && start < model.graph().face_count()) << "start=" << start;
  TM_CHECK(goal >= 0 && goal < model.graph().face_count()) << "goal=" << goal;
  switch (algorithm) {
    case SearchAlgorithm::kDijkstra:
      return Search(model, start, goal, false, false);
    case SearchAlgorithm::kAStar:
      return Search(model, start, goal, true, false);
    case SearchAlgorithm::kAStarLandmarks:
      if (!model.has_landmarks()) PrepareLandmarks(model);
      return Search(model, start, goal, true, true);
    case SearchAlgorithm::kBoostDijkstra:
      return BoostSearch(model, start, goal, false);
    case SearchAlgorithm::kBoostAStar:
      return BoostSearch(model, start, goal, true);
    case SearchAlgorithm::kBidirectionalAStar:
      return SearchBidirectional(model, start, goal);
  }
  return {};
}

SearchResult Searcher::Run(CostModel& model, int32_t start, int32_t goal, SearchAlgorithm algorithm,
                           SearchDirection direction) {
  if (algorithm == SearchAlgorithm::kBidirectionalAStar) return Run(model, start, goal, algorithm);
  if (direction == SearchDirection::kAuto) {
    const TerrainGraph& g = model.graph();
    direction = ChooseSearchDirection(g, g.Centroid(start).head<2>(), g.Centroid(goal).head<2>());
  }
  if (direction == SearchDirection::kForward) return Run(model, start, goal, algorithm);
  SearchResult r = Run(model, goal, start, algorithm);
  r.direction = SearchDirection::kReverse;
  if (r.reached) {
    std::reverse(r.faces.begin(), r.faces.end());
    return r;
  }
  // Unreachable: the reverse search settled the goal's side; the report wants the start's.
  SearchResult f = Run(model, start, goal, algorithm);
  AddCounts(r, &f);
  return f;
}

// The search loop, specialised at compile time: A* or Dijkstra, with or without landmarks, on the
// flat per-face records or on the CSR slots. Fills reached, nodes_expanded and edges_relaxed.
template <bool kAStar, bool kLandmarks, bool kFlat>
void Searcher::Loop(CostModel& model, int32_t start, int32_t goal, SearchResult* out) {
  const TerrainGraph& graph = model.graph();
  const CostModel::FlatFace* flat = kFlat ? model.flat_faces() : nullptr;
  const Eigen::Vector3d goal_c = graph.Centroid(goal);
  const uint8_t open = open_stamp_, closed = static_cast<uint8_t>(open + 1);
  // Dijkstra: Dinitz's bands of the shortest move's cost (RadixHeap::clear).
  heap_.clear(kAStar ? 0.0 : model.MinMoveCost());
  const Nodes nodes{g_.data(), parent_.data()};
  uint8_t* state = state_.data();
  const double* goal_row = kLandmarks ? model.LandmarkRow(goal) : nullptr;
  auto heuristic = [&](int32_t v) {
    const double geo = model.Heuristic(v, goal_c);
    if constexpr (kLandmarks) {
      return std::max(geo, model.LandmarkBound(v, goal_row));
    } else {
      return geo;
    }
  };
  int64_t expanded = 0, relaxed = 0;
  auto settled = [&](int32_t v) { return state[v] == closed; };
  Seed(nodes, state, start, open);
  heap_.push(kAStar ? heuristic(start) : 0.0, start);
  while (!heap_.empty()) {
    const int32_t u = heap_.pop(settled).second;
    if (state[u] == closed) continue;
    state[u] = closed;
    ++expanded;
    if (u == goal) {
      out->reached = true;
      break;
    }
    // The node's cost, not the key: with bands an older entry of the same band may come out
    // first, and A*'s key holds the heuristic.
    const double gu = nodes.g[u];
    auto relax = [&](int32_t v, float c) {
      const double ng = gu + static_cast<double>(c);
      if (!Lower(nodes, state, v, ng, u, open)) return;
      if constexpr (kAStar) {
        heap_.push(ng + heuristic(v), v);
      } else {
        heap_.push(ng, v);
      }
      if constexpr (kFlat) __builtin_prefetch(&flat[v]);
    };
    ExpandFace<kFlat>(
        model, u, &relaxed, settled,
        [&](int32_t v) {
          __builtin_prefetch(&nodes.g[v]);
          // The heuristic reads the centre (so does costing a move).
          if constexpr (kAStar) __builtin_prefetch(&graph.Centroid(v));
        },
        relax);
  }
  out->nodes_expanded = expanded;
  out->edges_relaxed = relaxed;
}

// Dijkstra (astar = false) or A* with a consistent heuristic: a face is settled when it leaves the
// queue with its final cost; stale queue entries (lazy deletion) are skipped.
SearchResult Searcher::Search(CostModel& model, int32_t start, int32_t goal, bool astar,
                              bool landmarks) {
  const auto t0 = std::chrono::steady_clock::now();
  const TerrainGraph& graph = model.graph();
  const int64_t computed_before = model.edges_computed();
  const Eigen::Vector3d goal_c = graph.Centroid(goal);
  NextStamp();
  const uint8_t closed = static_cast<uint8_t>(open_stamp_ + 1);
  SearchResult r;
  const bool flat = model.flat();
  if (!astar) {
    flat ? Loop<false, false, true>(model, start, goal, &r)
         : Loop<false, false, false>(model, start, goal, &r);
  } else if (!landmarks) {
    flat ? Loop<true, false, true>(model, start, goal, &r)
         : Loop<true, false, false>(model, start, goal, &r);
  } else {
    flat ? Loop<true, true, true>(model, start, goal, &r)
         : Loop<true, true, false>(model, start, goal, &r);
  }
  const Nodes nodes{g_.data(), parent_.data()};
  if (r.reached) {
    r.cost = nodes.g[goal];
    for (int32_t f = goal; f >= 0; f = nodes.parent[f]) r.faces.push_back(f);
    std::reverse(r.faces.begin(), r.faces.end());
    r.closest_face = goal;
    r.closest_distance_m = 0.0;
  } else {
    // Every reachable face is settled: the closest to the goal, by a scan (failure path only).
    r.cost = kInf;
    r.closest_face = start;
    r.closest_distance_m = kInf;
    for (int32_t f = 0; f < graph.face_count(); ++f) {
      if (state_[static_cast<size_t>(f)] != closed) continue;
      const double d = (graph.Centroid(f) - goal_c).norm();
      if (d < r.closest_distance_m) {
        r.closest_distance_m = d;
        r.closest_face = f;
      }
    }
  }
  r.costs_computed = model.edges_computed() - computed_before;
  r.time_s = Seconds(t0);
  return r;
}

// Bidirectional A* with average potentials (Ikeda et al. 1994; the "consistent approach" of
// Goldberg & Harrelson 2005): with p(f) = (h_goal(f) - h_start(f)) / 2, the reduced move cost
// c - p(u) + p(v) is the same in both directions and non-negative (both heuristics are
// consistent), so this is bidirectional Dijkstra on the reduced costs: the side grown from the
// start keys a face g + p(f) - p(start), the side grown from the goal g - p(f) + p(goal). mu is the
// best start-goal cost met so far; the search stops when the two sides' last keys taken out (each
// a lower bound of its queue) sum to at least mu in reduced terms. The side with the shorter queue
// grows next (Pohl's cardinality rule), so the side in the sparser part of the mesh goes further.
// Returns the face where the two sides meet on the optimal path (-1: unreachable).
template <bool kFlat>
int32_t Searcher::LoopBidirectional(CostModel& model, int32_t start, int32_t goal,
                                    SearchResult* out) {
  const TerrainGraph& graph = model.graph();
  const CostModel::FlatFace* flat = kFlat ? model.flat_faces() : nullptr;
  const Eigen::Vector3d start_c = graph.Centroid(start), goal_c = graph.Centroid(goal);
  const uint8_t open = open_stamp_, closed = static_cast<uint8_t>(open + 1);
  const Nodes nodes[2] = {{g_.data(), parent_.data()}, {g_rev_.data(), parent_rev_.data()}};
  uint8_t* states[2] = {state_.data(), state_rev_.data()};
  RadixHeap* heap[2] = {&heap_, &heap_rev_};
  auto potential = [&](int32_t f) {
    return 0.5 * (model.Heuristic(f, goal_c) - model.Heuristic(f, start_c));
  };
  // Key offsets: forward g + p(f) - p(start), reverse g - p(f) + p(goal).
  const double sign[2] = {1.0, -1.0};
  const double offset[2] = {-potential(start), potential(goal)};
  const double mu_offset = potential(goal) - potential(start);  // reduced = cost + this
  double mu = kInf;
  int32_t meet = -1;
  double last[2] = {0.0, 0.0};
  int64_t expanded = 0, relaxed = 0;
  for (int side = 0; side < 2; ++side) {
    heap[side]->clear();
    const int32_t origin = side == 0 ? start : goal;
    Seed(nodes[side], states[side], origin, open);
    heap[side]->push(0.0, origin);
  }
  if (start == goal) {
    mu = 0.0;
    meet = start;
  }
  while (!heap[0]->empty() && !heap[1]->empty()) {
    const int side = heap[0]->size() <= heap[1]->size() ? 0 : 1;
    const int other = 1 - side;
    uint8_t* my_state = states[side];
    auto settled = [&](int32_t v) { return my_state[v] == closed; };
    const auto [key, u] = heap[side]->pop(settled);
    if (my_state[u] == closed) continue;
    last[side] = key;
    if (last[0] + last[1] >= mu + mu_offset) break;
    my_state[u] = closed;
    ++expanded;
    const Nodes& mine = nodes[side];
    const double* theirs = nodes[other].g;
    const uint8_t* their_state = states[other];
    const double gu = mine.g[u];
    auto relax = [&](int32_t v, float c) {
      const double ng = gu + static_cast<double>(c);
      if (!Lower(mine, my_state, v, ng, u, open)) return;
      heap[side]->push(std::max(0.0, ng + sign[side] * potential(v) + offset[side]), v);
      if ((their_state[v] == open || their_state[v] == closed) && ng + theirs[v] < mu) {
        mu = ng + theirs[v];
        meet = v;
      }
      if constexpr (kFlat) __builtin_prefetch(&flat[v]);
    };
    ExpandFace<kFlat>(
        model, u, &relaxed, settled,
        [&](int32_t v) {
          __builtin_prefetch(&mine.g[v]);
          __builtin_prefetch(&theirs[v]);
          __builtin_prefetch(&graph.Centroid(v));  // the potential reads it
        },
        relax);
  }
  out->nodes_expanded = expanded;
  out->edges_relaxed = relaxed;
  return meet;
}

SearchResult Searcher::SearchBidirectional(CostModel& model, int32_t start, int32_t goal) {
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t computed_before = model.edges_computed();
  if (g_rev_.size() != g_.size()) {
    g_rev_.assign(g_.size(), kInf);
    parent_rev_.assign(g_.size(), -1);
    state_rev_.assign(g_.size(), 0);
  }
  NextStamp();
  SearchResult r;
  r.direction = SearchDirection::kBoth;
  const int32_t meet = model.flat() ? LoopBidirectional<true>(model, start, goal, &r)
                                    : LoopBidirectional<false>(model, start, goal, &r);
  if (meet >= 0) {
    r.reached = true;
    // The two half-paths through the meeting face (their current costs: optimal at the stop).
    for (int32_t f = meet; f >= 0; f = parent_[static_cast<size_t>(f)]) r.faces.push_back(f);
    std::reverse(r.faces.begin(), r.faces.end());
    for (int32_t f = parent_rev_[static_cast<size_t>(meet)]; f >= 0;
         f = parent_rev_[static_cast<size_t>(f)]) {
      r.faces.push_back(f);
    }
    r.cost = g_[static_cast<size_t>(meet)] + g_rev_[static_cast<size_t>(meet)];
    r.closest_face = goal;
    r.closest_distance_m = 0.0;
  }
  r.costs_computed = model.edges_computed() - computed_before;
  r.time_s = Seconds(t0);
  if (r.reached) return r;
  // Unreachable: the report wants the closest face the start reaches, which the one-way search
  // from the start settles (its counts and time include this search's).
  SearchResult f = Search(model, start, goal, true, false);
  AddCounts(r, &f);
  return f;
}

double Searcher::PrepareLandmarks(CostModel& model, int32_t count) {
  const auto t0 = std::chrono::steady_clock::now();
  const TerrainGraph& graph = model.graph();
  TM_CHECK(count > 0) << "count=" << count;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  int64_t n = 0;
  for (int32_t f = 0; f < graph.face_count(); ++f) {
    if (graph.Component(f) != graph.largest_component()) continue;
    centre += graph.Centroid(f).head<2>();
    ++n;
  }
  centre /= static_cast<double>(std::max<int64_t>(n, 1));
  std::vector<int32_t> best(static_cast<size_t>(count), -1);
  std::vector<double> far(static_cast<size_t>(count), -1.0);
  for (int32_t f = 0; f < graph.face_count(); ++f) {
    if (graph.Component(f) != graph.largest_component()) continue;
    const Eigen::Vector2d d = graph.Centroid(f).head<2>() - centre;
    const double angle = std::atan2(d.y(), d.x()) + 3.14159265358979323846;
    const auto sector = std::min<int32_t>(
        count - 1, static_cast<int32_t>(angle / (2.0 * 3.14159265358979323846) * count));
    if (d.squaredNorm() > far[static_cast<size_t>(sector)] && model.Passable(f)) {
      far[static_cast<size_t>(sector)] = d.squaredNorm();
      best[static_cast<size_t>(sector)] = f;
    }
  }
  std::vector<int32_t> faces;
  for (int32_t f : best) {
    if (f >= 0) faces.push_back(f);
  }
  std::vector<double> table(faces.size() * static_cast<size_t>(graph.face_count()));
  std::vector<double> dist;
  for (size_t l = 0; l < faces.size(); ++l) {
    FullDijkstra(model, faces[l], &dist);
    for (size_t f = 0; f < dist.size(); ++f) table[f * faces.size() + l] = dist[f];
  }
  model.SetLandmarks(std::move(faces), std::move(table));
  return Seconds(t0);
}

int64_t Searcher::FullDijkstra(CostModel& model, int32_t start, std::vector<double>* dist) {
  const CostModel::FlatFace* flat = model.flat() ? model.flat_faces() : nullptr;
  NextStamp();
  const uint8_t open = open_stamp_, closed = static_cast<uint8_t>(open + 1);
  heap_.clear(model.MinMoveCost());
  // The costs go straight into *dist (+inf where never reached: every face reached is settled).
  dist->assign(g_.size(), kInf);
  const Nodes nodes{dist->data(), parent_.data()};
  uint8_t* state = state_.data();
  Seed(nodes, state, start, open);
  heap_.push(0.0, start);
  int64_t settled = 0;
  while (!heap_.empty()) {
    const int32_t u = heap_.pop([&](int32_t v) { return state[v] == closed; }).second;
    if (state[u] == closed) continue;
    state[u] = closed;
    ++settled;
    const double gu = nodes.g[u];  // as in Loop
    auto relax = [&](int32_t v, float c) {
      const double ng = gu + static_cast<double>(c);
      if (!Lower(nodes, state, v, ng, u, open)) return;
      heap_.push(ng, v);
      if (flat != nullptr) __builtin_prefetch(&flat[v]);
    };
    // Not ExpandFace: a full Dijkstra skips its prefetch of the footprints of uncosted moves
    // (measured 2-5 % slower with it on warm costs).
    if (flat != nullptr) {
      const CostModel::FlatFace& ff = flat[u];
      for (int k = 0; k < 3; ++k) {
        if (ff.neighbor[k] >= 0) __builtin_prefetch(&nodes.g[ff.neighbor[k]]);
      }
      for (int k = 0; k < 3; ++k) {
        const int32_t v = ff.neighbor[k];
        if (v < 0 || state[v] == closed) continue;
        const float c = std::isnan(ff.cost[k]) ? model.FlatCost(u, k) : ff.cost[k];
        if (c != CostModel::kImpassable) relax(v, c);
      }
    } else {
      const uint32_t* row = model.graph().row_start();
      const uint32_t* col = model.graph().column();
      for (uint32_t s = row[u]; s < row[u + 1]; ++s) {
        const auto v = static_cast<int32_t>(col[s]);
        if (state[v] == closed) continue;
        const float c = model.SlotCost(s);
        if (c != CostModel::kImpassable) relax(v, c);
      }
    }
  }
  return settled;
}

}  // namespace terramesh::planning
