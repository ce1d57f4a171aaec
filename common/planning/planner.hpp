// The planner end to end (seed §4): locate start and goal, search, waypoints, simplification,
// segments. Planner owns the graph, the point locator, a search workspace and one lazily filled
// CostModel per cost profile, so replanning with the same profile reuses the costs already
// computed. docs/planning.md.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/triangle_mesh.hpp"
#include "common/planning/cost_model.hpp"
#include "common/planning/path.hpp"
#include "common/planning/point_locator.hpp"
#include "common/planning/search.hpp"
#include "common/planning/terrain_graph.hpp"

namespace terramesh::planning {

struct PlanRequest {
  double start_x_m = 0.0, start_y_m = 0.0;
  std::optional<double> start_z_m;  // needed only where the mesh is multi-level
  double goal_x_m = 0.0, goal_y_m = 0.0;
  std::optional<double> goal_z_m;
  // A* grown from both ends (search.hpp): fewest faces costed on every map measured
  // (docs/planning.md §Bidirectional A*).
  SearchAlgorithm algorithm = SearchAlgorithm::kBidirectionalAStar;
  // The end a one-way search grows from (search.hpp); the path and its cost do not depend on it.
  SearchDirection direction = SearchDirection::kAuto;
  bool simplify = true;
  SimplifyConfig simplify_config;
  SegmentConfig segments;
  // A start on an impassable face is an error unless a passable face has its centre within this
  // distance (in plan) of the start: the plan then begins at the nearest such face's centre. So
  // is a start on a passable sliver shut in by impassable ground (its faces fit in the disc):
  // the plan begins at the nearest passable face in the disc from which the goal is reachable.
  // For a rover planning from where it stands, whose own mesh can put a sliver of unseen or
  // shadowed ground under it; 0 (the default) keeps the start strict.
  double start_escape_radius_m = 0.0;
};

struct PlanTimings {
  double locate_s = 0.0, search_s = 0.0, simplify_s = 0.0, segment_s = 0.0, total_s = 0.0;
};

struct PlanResult {
  std::string cost_profile;  // CostProfile::ToString()
  SearchAlgorithm algorithm = SearchAlgorithm::kBidirectionalAStar;
  SearchDirection direction = SearchDirection::kForward;  // the one searched (kBoth: both ends)
  Location start, goal;
  // > 0: the start face was impassable or shut in (start_escape_radius_m); the plan begins this
  // far away.
  double start_escape_m = 0.0;
  std::vector<int32_t> faces;           // the optimal face path
  std::vector<Waypoint> raw_waypoints;  // triangle centres (RawWaypoints)
  std::vector<Waypoint> waypoints;      // after simplification (= raw when disabled)
  std::vector<PathSegment> segments;
  double raw_length_m = 0.0, length_m = 0.0;  // 3-D polyline lengths
  double cost = 0.0;                          // the optimal cost
  double max_slope_rad = 0.0;                 // steepest face under the simplified path
  int64_t nodes_expanded = 0, edges_relaxed = 0, costs_computed = 0;
  int64_t simplify_runs_tested = 0;
  PlanTimings timings;
};

// One plan over an existing graph, locator, search workspace and cost model.
// Errors: a bad coordinate (InvalidArgument), a point off the mesh (OutOfRange), a start or goal
// on an impassable face (InvalidArgument naming the limit it breaks), an unreachable goal
// (NotFound, with how close the search got).
Result<PlanResult> PlanPath(CostModel& model, const PointLocator& locator, Searcher& searcher,
                            const PlanRequest& request);

class Planner {
 public:
  static Result<Planner> Create(TriangleMesh mesh);

  Result<PlanResult> Plan(const CostProfile& profile, const PlanRequest& request);

  const TerrainGraph& graph() const { return *graph_; }
  const PointLocator& locator() const { return *locator_; }
  // The cached cost model of a profile (created on first use).
  CostModel& Model(const CostProfile& profile);

 private:
  Planner() = default;
  std::unique_ptr<TerrainGraph> graph_;
  std::unique_ptr<PointLocator> locator_;
  std::unique_ptr<Searcher> searcher_;
  std::map<std::string, std::unique_ptr<CostModel>> models_;
};

// "slope 31.2 deg > max 25 deg" style description of why face f is impassable (or "safe").
std::string DescribeVerdict(CostModel& model, int32_t f);

}  // namespace terramesh::planning
