#include "common/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <sstream>
#include <unordered_set>

namespace terramesh::planning {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string Point2(double x, double y) {
  std::ostringstream os;
  os << "(" << x << ", " << y << ")";
  return os.str();
}

}  // namespace

std::string DescribeVerdict(CostModel& model, int32_t f) {
  const FaceVerdict v = model.Verdict(f);
  const HardLimits& lim = model.profile().limits;
  std::ostringstream os;
  os.precision(3);
  switch (v) {
    case FaceVerdict::kSafe:
    case FaceVerdict::kUnknown:
      os << "safe";
      break;
    case FaceVerdict::kDegenerate:
      os << "degenerate (zero-area) face";
      break;
    case FaceVerdict::kSlope:
      os << "face slope " << RadToDeg(model.graph().SlopeRad(f)) << " deg > max_slope "
         << RadToDeg(lim.max_slope_rad) << " deg";
      break;
    case FaceVerdict::kTilt:
      os << "footprint plane slope " << RadToDeg(model.Footprint(f).tilt_rad) << " deg > max_slope "
         << RadToDeg(lim.max_slope_rad) << " deg";
      break;
    case FaceVerdict::kStep:
      os << "step " << model.Footprint(f).step_m << " m under the footprint > max_step "
         << lim.max_step_m << " m";
      break;
    case FaceVerdict::kRoughness:
      os << "roughness " << model.Footprint(f).roughness_m << " m > max_roughness "
         << lim.max_roughness_m << " m";
      break;
  }
  return os.str();
}

namespace {

// The faces reachable from the start's face through faces whose centres lie within radius_m of
// it (in plan), the start's face first; with the passable ones, nearest centre first.
struct FacesAround {
  std::vector<int32_t> all;
  std::vector<int32_t> passable;  // nearest first (among equally near ones, the last met)
};
FacesAround FacesWithin(CostModel& model, const Location& start, double radius_m) {
  const TerrainGraph& g = model.graph();
  const Eigen::Vector2d p = start.point.head<2>();
  const double r2 = radius_m * radius_m;
  FacesAround out;
  out.all.push_back(start.face);
  std::unordered_set<int32_t> seen{start.face};
  std::vector<std::pair<double, int32_t>> passable;
  for (size_t i = 0; i < out.all.size(); ++i) {
    const int32_t f = out.all[i];
    for (int k = 0; k < 3; ++k) {
      const int32_t n = g.NeighborAcross(f, k);
      if (n < 0 || !seen.insert(n).second) continue;
      const double d2 = (g.Centroid(n).head<2>() - p).squaredNorm();
      if (d2 > r2) continue;
      out.all.push_back(n);
      if (model.Passable(n)) passable.push_back({d2, n});
    }
  }
  // Stable on the reversed list: equally near faces keep the last met first.
  std::reverse(passable.begin(), passable.end());
  std::stable_sort(passable.begin(), passable.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [d2, f] : passable) out.passable.push_back(f);
  return out;
}

// Moves the start to face f's centre, noting how far that is from the requested start.
void MoveStart(const TerrainGraph& graph, int32_t f, PlanResult* out) {
  out->start_escape_m = (graph.Centroid(f).head<2>() - out->start.point.head<2>()).norm();
  out->start.face = f;
  out->start.point = graph.Centroid(f);
}

}  // namespace

Result<PlanResult> PlanPath(CostModel& model, const PointLocator& locator, Searcher& searcher,
                            const PlanRequest& request) {
  const auto t_total = std::chrono::steady_clock::now();
  TM_RETURN_IF_ERROR(request.segments.Validate());
  const TerrainGraph& graph = model.graph();
  PlanResult out;
  out.cost_profile = model.profile().ToString();
  out.algorithm = request.algorithm;

  auto t0 = std::chrono::steady_clock::now();
  auto start = locator.Locate(request.start_x_m, request.start_y_m, request.start_z_m);
  if (!start.ok()) return Error{start.error().code, "start: " + start.error().message};
  auto goal = locator.Locate(request.goal_x_m, request.goal_y_m, request.goal_z_m);
  if (!goal.ok()) return Error{goal.error().code, "goal: " + goal.error().message};
  out.timings.locate_s = Since(t0);
  out.start = *start;
  out.goal = *goal;
  const Location requested_start = out.start;
  // The faces around the start, gathered only when an escape is allowed and needed.
  std::optional<FacesAround> around;
  auto faces_around = [&]() -> const FacesAround& {
    if (!around) around = FacesWithin(model, requested_start, request.start_escape_radius_m);
    return *around;
  };
  const bool may_escape = request.start_escape_radius_m > 0.0;
  if (may_escape && !model.Passable(out.start.face) && !faces_around().passable.empty()) {
    MoveStart(graph, faces_around().passable.front(), &out);
  }
  if (!model.Passable(out.start.face)) {
    return InvalidArgument("start " + Point2(request.start_x_m, request.start_y_m) +
                           " is on impassable face " + std::to_string(out.start.face) + ": " +
                           DescribeVerdict(model, out.start.face));
  }
  if (!model.Passable(out.goal.face)) {
    return InvalidArgument("goal " + Point2(request.goal_x_m, request.goal_y_m) +
                           " is on impassable face " + std::to_string(out.goal.face) + ": " +
                           DescribeVerdict(model, out.goal.face));
  }

  t0 = std::chrono::steady_clock::now();
  SearchResult sr =
      searcher.Run(model, out.start.face, out.goal.face, request.algorithm, request.direction);
  // A start shut in by impassable ground (a passable sliver no bigger than the escape disc, the
  // same unseen or shadowed ground as an impassable start face): the plan begins at the nearest
  // passable face within the radius from which the goal is reachable. A candidate whose search
  // settles more faces than the disc holds is beyond the sliver: the goal is unreachable.
  const auto pocket =
      may_escape && !sr.reached ? static_cast<int64_t>(faces_around().all.size()) : int64_t{0};
  if (!sr.reached && sr.nodes_expanded <= pocket) {
    for (int32_t f : faces_around().passable) {
      if (f == out.start.face) continue;
      SearchResult again =
          searcher.Run(model, f, out.goal.face, request.algorithm, request.direction);
      if (again.reached) {
        out.start = requested_start;
        MoveStart(graph, f, &out);
        sr = std::move(again);
        break;
      }
      if (again.nodes_expanded > pocket) break;
    }
  }
  out.direction = sr.direction;
  out.timings.search_s = Since(t0);
  out.nodes_expanded = sr.nodes_expanded;
  out.edges_relaxed = sr.edges_relaxed;
  out.costs_computed = sr.costs_computed;
  if (!sr.reached) {
    std::ostringstream os;
    os << "goal " << Point2(request.goal_x_m, request.goal_y_m) << " is unreachable from start "
       << Point2(request.start_x_m, request.start_y_m) << " under cost " << out.cost_profile
       << ": the search settled " << sr.nodes_expanded << " faces";
    if (sr.closest_face >= 0) {
      const Eigen::Vector3d& c = graph.Centroid(sr.closest_face);
      os << "; the closest it got is face " << sr.closest_face << " at (" << c.x() << ", " << c.y()
         << ", " << c.z() << "), " << sr.closest_distance_m << " m from the goal";
    }
    return NotFound(os.str());
  }
  out.faces = std::move(sr.faces);
  out.cost = sr.cost;

  t0 = std::chrono::steady_clock::now();
  out.raw_waypoints = RawWaypoints(model, out.faces, out.start.point, out.goal.point);
  if (request.simplify) {
    SimplifyResult simp = SimplifyPath(model, out.raw_waypoints, request.simplify_config);
    out.waypoints = std::move(simp.waypoints);
    out.simplify_runs_tested = simp.runs_tested;
  } else {
    out.waypoints = out.raw_waypoints;
  }
  out.timings.simplify_s = Since(t0);
  out.raw_length_m = PolylineLength(out.raw_waypoints);
  out.length_m = PolylineLength(out.waypoints);

  t0 = std::chrono::steady_clock::now();
  auto segments = SegmentPath(model, out.waypoints, request.segments);
  if (!segments.ok()) return segments.error();
  out.segments = std::move(*segments);
  for (const auto& s : out.segments)
    out.max_slope_rad = std::max(out.max_slope_rad, s.max_slope_rad);
  out.timings.segment_s = Since(t0);
  out.timings.total_s = Since(t_total);
  return out;
}

Result<Planner> Planner::Create(TriangleMesh mesh) {
  auto graph = TerrainGraph::Build(std::move(mesh));
  if (!graph.ok()) return graph.error();
  Planner p;
  p.graph_ = std::make_unique<TerrainGraph>(std::move(*graph));
  p.locator_ = std::make_unique<PointLocator>(*p.graph_);
  p.searcher_ = std::make_unique<Searcher>(p.graph_->face_count());
  return p;
}

CostModel& Planner::Model(const CostProfile& profile) {
  auto& slot = models_[profile.ToString()];
  if (!slot) slot = std::make_unique<CostModel>(*graph_, profile);
  return *slot;
}

Result<PlanResult> Planner::Plan(const CostProfile& profile, const PlanRequest& request) {
  return PlanPath(Model(profile), *locator_, *searcher_, request);
}

}  // namespace terramesh::planning
