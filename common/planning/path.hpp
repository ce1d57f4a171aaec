// From a face path to something a rover can drive (seed §4 steps 3 and 4): waypoints at the
// triangle centres, the simplification that removes their saw-tooth while staying on safe ground,
// and the cut into 20-30 m segments for operator approval (seed §5). docs/planning.md §Path.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/planning/cost_model.hpp"

namespace terramesh::planning {

struct Waypoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  int32_t face = -1;        // the face the point lies on
  double cost_to_here = 0;  // the search's cost from the start to this point
};

// The waypoints of a face path: the exact start point, the centre of every intermediate face, the
// exact goal point; where the straight move between two consecutive points would leave their two
// faces (an obtuse triangle), the midpoint of the shared edge is inserted, so every piece of the
// raw path lies on the faces the search chose. faces[0] holds start, faces.back() holds goal.
std::vector<Waypoint> RawWaypoints(CostModel& model, const std::vector<int32_t>& faces,
                                   const Eigen::Vector3d& start, const Eigen::Vector3d& goal);

// The faces a straight plan-view run from p (on face from_face) to q crosses, walked across the
// adjacency (so it stays on one level of a multi-level mesh).
struct RunWalk {
  bool ok = false;             // reached q with every face and crossed edge passable
  std::string failure;         // why not, when !ok
  std::vector<int32_t> faces;  // crossed, in order (the last holds q when ok)
  double max_slope_rad = 0.0;  // steepest face crossed
};
RunWalk WalkRun(CostModel& model, int32_t from_face, const Eigen::Vector3d& p,
                const Eigen::Vector3d& q);

struct SimplifyConfig {
  // Also refuse a run that crosses a face steeper than the steepest face of the raw path it
  // replaces, so a slope-minimising path is not straightened over a hill.
  bool preserve_max_slope = true;
};

struct SimplifyResult {
  std::vector<Waypoint> waypoints;  // a subsequence of the raw waypoints (first and last kept)
  std::vector<int32_t> raw_index;   // index of each kept waypoint in the raw list
  int64_t runs_tested = 0;
};

// Greedy string pulling: from each kept waypoint, the farthest later one whose straight run walks
// only over passable faces and edges (found by galloping then bisection; every accepted run is
// walked, so safety does not rest on monotonicity). Never longer than the raw path (each run
// replaces a sub-chain by its chord).
SimplifyResult SimplifyPath(CostModel& model, const std::vector<Waypoint>& raw,
                            const SimplifyConfig& config = {});

struct SegmentConfig {
  double min_length_m = 20.0;  // a segment ends at the farthest waypoint in [min, max] from its
  double max_length_m = 30.0;  // start, or is cut at max inside a run; the last may be shorter
  // A path that needs more segments is refused (InvalidArgument), so a tiny max_length_m costs
  // neither unbounded time nor memory.
  size_t max_segments = 1000;
  Status Validate() const;
};

struct PathSegment {
  int32_t index = 0;
  // From the segment's start to its end, inclusive: path waypoints, and a cut point on the
  // straight run where the segment ends inside one.
  std::vector<Eigen::Vector3d> waypoints;
  double length_m = 0.0;       // 3-D length of the polyline
  double cost = 0.0;           // the search's cost of the part of the optimal path it covers
  double max_slope_rad = 0.0;  // steepest face under the segment's runs
  // End pose: the end point with z the ground under it, and the heading of the last run (map
  // frame, yaw from +x).
  double end_x_m = 0.0, end_y_m = 0.0, end_z_m = 0.0, end_yaw_rad = 0.0;
};

// Cuts the (simplified) path into segments; the waypoints' cost_to_here give each one its cost
// (linear along a run that a cut splits).
Result<std::vector<PathSegment>> SegmentPath(CostModel& model, const std::vector<Waypoint>& path,
                                             const SegmentConfig& config);

double PolylineLength(const std::vector<Waypoint>& path);

}  // namespace terramesh::planning
