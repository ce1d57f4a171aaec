#include "common/planning/path.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/planning/point_locator.hpp"

namespace terramesh::planning {
namespace {

inline double Orient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// Whether the plan-view segment p -> q meets the segment a -> b (endpoints included).
bool CrossesEdge(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                 const Eigen::Vector3d& b) {
  const double oa = Orient(p, q, a), ob = Orient(p, q, b);
  const double op = Orient(a, b, p), oq = Orient(a, b, q);
  return ((oa <= 0.0 && ob >= 0.0) || (oa >= 0.0 && ob <= 0.0)) &&
         ((op <= 0.0 && oq >= 0.0) || (op >= 0.0 && oq <= 0.0));
}

}  // namespace

double PolylineLength(const std::vector<Waypoint>& path) {
  double len = 0.0;
  for (size_t i = 1; i < path.size(); ++i) len += (path[i].point - path[i - 1].point).norm();
  return len;
}

std::vector<Waypoint> RawWaypoints(CostModel& model, const std::vector<int32_t>& faces,
                                   const Eigen::Vector3d& start, const Eigen::Vector3d& goal) {
  TM_CHECK(!faces.empty());
  const TerrainGraph& g = model.graph();
  std::vector<Waypoint> out;
  out.push_back({start, faces.front(), 0.0});
  double cum = 0.0;
  for (size_t k = 1; k < faces.size(); ++k) {
    const int32_t e = g.EdgeBetween(faces[k - 1], faces[k]);
    TM_CHECK(e >= 0) << "faces " << faces[k - 1] << " and " << faces[k] << " are not adjacent";
    const double c = static_cast<double>(model.EdgeCost(e));
    const Eigen::Vector3d& p = out.back().point;
    const Eigen::Vector3d q = k + 1 == faces.size() ? goal : g.Centroid(faces[k]);
    const GraphEdge& ge = g.edge(e);
    const Eigen::Vector3d& a = g.mesh().vertices[static_cast<size_t>(ge.vertex_a)];
    const Eigen::Vector3d& b = g.mesh().vertices[static_cast<size_t>(ge.vertex_b)];
    if (!CrossesEdge(p, q, a, b)) out.push_back({0.5 * (a + b), faces[k - 1], cum + 0.5 * c});
    cum += c;
    out.push_back({q, faces[k], cum});
  }
  if (faces.size() == 1) out.push_back({goal, faces.front(), 0.0});
  return out;
}

// Straight walk (Devillers, Pion & Teillaud 2002) along p -> q. In a face with counter-clockwise
// vertices, the run leaves through the edge (A_k, A_k+1) whose start is strictly right of the line
// and whose end is left of or on it; q is in the face when it is not beyond that edge.
RunWalk WalkRun(CostModel& model, int32_t from_face, const Eigen::Vector3d& p,
                const Eigen::Vector3d& q) {
  const TerrainGraph& g = model.graph();
  const TriangleMesh& m = g.mesh();
  RunWalk w;
  int32_t f = from_face;
  const int32_t limit = g.face_count() + 8;
  for (int32_t step = 0; step < limit; ++step) {
    if (!model.Passable(f)) {
      w.faces.push_back(f);
      w.failure = "crosses impassable face " + std::to_string(f) + " (" +
                  std::string(ToString(model.Verdict(f))) + ")";
      return w;
    }
    w.faces.push_back(f);
    w.max_slope_rad = std::max(w.max_slope_rad, g.SlopeRad(f));
    const Face& t = m.faces[static_cast<size_t>(f)];
    const Eigen::Vector3d* v[3] = {&m.vertices[static_cast<size_t>(t[0])],
                                   &m.vertices[static_cast<size_t>(t[1])],
                                   &m.vertices[static_cast<size_t>(t[2])]};
    const double o[3] = {Orient(p, q, *v[0]), Orient(p, q, *v[1]), Orient(p, q, *v[2])};
    int exit = -1;
    for (int k = 0; k < 3; ++k) {
      if (o[k] < 0.0 && o[(k + 1) % 3] >= 0.0) exit = k;
    }
    if (exit < 0) {
      // The line misses this face (p and q coincide in plan, or rounding): done if q is here.
      if (FaceContainsXY(g, f, q.x(), q.y())) {
        w.ok = true;
        return w;
      }
      w.failure = "lost the run at face " + std::to_string(f);
      return w;
    }
    if (Orient(*v[exit], *v[(exit + 1) % 3], q) >= 0.0) {
      w.ok = true;
      return w;
    }
    const int32_t next = g.NeighborAcross(f, exit);
    if (next < 0) {
      w.failure = "leaves the mesh at face " + std::to_string(f);
      return w;
    }
    const int32_t e = g.EdgeBetween(f, next);
    if (model.EdgeCost(e) == CostModel::kImpassable) {
      w.failure = "crosses impassable edge between faces " + std::to_string(f) + " and " +
                  std::to_string(next);
      return w;
    }
    f = next;
  }
  w.failure = "walk did not terminate";
  return w;
}

SimplifyResult SimplifyPath(CostModel& model, const std::vector<Waypoint>& raw,
                            const SimplifyConfig& config) {
  SimplifyResult out;
  const auto n = static_cast<int32_t>(raw.size());
  if (n == 0) return out;
  const TerrainGraph& g = model.graph();
  // Steepest face between raw waypoints i and j (prefix maxima would not do: a range maximum).
  auto raw_max_slope = [&](int32_t i, int32_t j) {
    double s = 0.0;
    for (int32_t k = i; k <= j; ++k) s = std::max(s, g.SlopeRad(raw[static_cast<size_t>(k)].face));
    return s;
  };
  auto run_ok = [&](int32_t i, int32_t j) {
    ++out.runs_tested;
    const Waypoint& a = raw[static_cast<size_t>(i)];
    const Waypoint& b = raw[static_cast<size_t>(j)];
    const RunWalk w = WalkRun(model, a.face, a.point, b.point);
    if (!w.ok) return false;
    // The walk must end on b's surface (a different level over the same (x, y) does not count).
    const int32_t end = w.faces.back();
    if (end != b.face && std::abs(g.HeightOnFace(end, b.point.x(), b.point.y()) - b.point.z()) >
                             0.05 + 0.01 * (b.point - a.point).norm()) {
      return false;
    }
    return !config.preserve_max_slope || w.max_slope_rad <= raw_max_slope(i, j) + 1e-12;
  };
  int32_t i = 0;
  out.waypoints.push_back(raw[0]);
  out.raw_index.push_back(0);
  while (i < n - 1) {
    // Consecutive raw waypoints lie on their faces by construction: always acceptable.
    int32_t ok = i + 1, bad = n;
    for (int32_t step = 1;;) {
      const int32_t j = std::min(ok + step, n - 1);
      if (j == ok) break;
      if (run_ok(i, j)) {
        ok = j;
        step *= 2;
      } else {
        bad = j;
        break;
      }
    }
    while (bad - ok > 1 && bad < n) {
      const int32_t mid = ok + (bad - ok) / 2;
      if (run_ok(i, mid)) {
        ok = mid;
      } else {
        bad = mid;
      }
    }
    out.waypoints.push_back(raw[static_cast<size_t>(ok)]);
    out.raw_index.push_back(ok);
    i = ok;
  }
  return out;
}

Status SegmentConfig::Validate() const {
  if (!(max_length_m > 0.0) || !std::isfinite(max_length_m)) {
    return InvalidArgument("segment max_length_m = " + std::to_string(max_length_m) +
                           " must be finite and > 0");
  }
  if (!(min_length_m >= 0.0) || min_length_m > max_length_m) {
    return InvalidArgument("segment min_length_m = " + std::to_string(min_length_m) +
                           " must be in [0, max_length_m = " + std::to_string(max_length_m) + "]");
  }
  if (max_segments == 0) return InvalidArgument("segment max_segments = 0 must be > 0");
  return Status::Ok();
}

Result<std::vector<PathSegment>> SegmentPath(CostModel& model, const std::vector<Waypoint>& path,
                                             const SegmentConfig& config) {
  TM_RETURN_IF_ERROR(config.Validate());
  std::vector<PathSegment> segments;
  if (path.size() < 2) return segments;
  const TerrainGraph& g = model.graph();
  std::vector<double> arc(path.size(), 0.0);
  for (size_t k = 1; k < path.size(); ++k) {
    arc[k] = arc[k - 1] + (path[k].point - path[k - 1].point).norm();
  }
  const double total = arc.back();
  // Every segment is at most max_length_m long: fewer than total / max cannot cover the path.
  if (const double needed = std::floor(total / config.max_length_m);
      needed >= static_cast<double>(config.max_segments)) {
    return InvalidArgument("segments: a " + std::to_string(total) + " m path needs at least " +
                           std::to_string(static_cast<int64_t>(needed) + 1) +
                           " segments of at most " + std::to_string(config.max_length_m) +
                           " m (the limit is " + std::to_string(config.max_segments) + ")");
  }
  // The current segment starts at `from` (a point on run [k, k+1], or waypoint k itself).
  Waypoint from = path[0];
  double from_arc = 0.0;
  size_t k = 0;  // last waypoint at or before `from`
  while (from_arc < total - 1e-9) {
    if (segments.size() >= config.max_segments) {
      return InvalidArgument("segments: the path needs more than " +
                             std::to_string(config.max_segments) + " segments of " +
                             std::to_string(config.min_length_m) + " to " +
                             std::to_string(config.max_length_m) + " m");
    }
    PathSegment seg;
    seg.index = static_cast<int32_t>(segments.size());
    seg.waypoints.push_back(from.point);
    Waypoint end;
    double end_arc;
    size_t end_k;  // last waypoint strictly inside or at the end of the segment
    if (total - from_arc <= config.max_length_m) {
      end = path.back();
      end_arc = total;
      end_k = path.size() - 1;
    } else {
      // The farthest waypoint within [min, max] of the start, else a cut at max.
      size_t best = 0;
      for (size_t j = k + 1; j < path.size() && arc[j] - from_arc <= config.max_length_m; ++j) {
        if (arc[j] - from_arc >= config.min_length_m) best = j;
      }
      if (best != 0) {
        end = path[best];
        end_arc = arc[best];
        end_k = best;
      } else {
        end_arc = from_arc + config.max_length_m;
        size_t j = k;
        while (arc[j + 1] < end_arc) ++j;
        const double tau = (end_arc - arc[j]) / (arc[j + 1] - arc[j]);
        const Waypoint& a = path[j];
        const Waypoint& b = path[j + 1];
        end.point = a.point + tau * (b.point - a.point);
        end.cost_to_here = a.cost_to_here + tau * (b.cost_to_here - a.cost_to_here);
        // The cut stays on the straight run; the face under it gives the ground height.
        const RunWalk w = WalkRun(model, a.face, a.point, end.point);
        end.face = w.faces.empty() ? a.face : w.faces.back();
        end_k = j;
      }
    }
    for (size_t j = k + 1; j <= end_k && arc[j] < end_arc - 1e-12; ++j) {
      seg.waypoints.push_back(path[j].point);
    }
    seg.waypoints.push_back(end.point);
    // Length, max slope (walking each run), cost and end pose.
    Waypoint run_from = from;
    for (size_t s = 1; s < seg.waypoints.size(); ++s) {
      seg.length_m += (seg.waypoints[s] - seg.waypoints[s - 1]).norm();
      const RunWalk w = WalkRun(model, run_from.face, seg.waypoints[s - 1], seg.waypoints[s]);
      seg.max_slope_rad = std::max(seg.max_slope_rad, w.max_slope_rad);
      if (!w.faces.empty()) run_from.face = w.faces.back();
    }
    seg.cost = end.cost_to_here - from.cost_to_here;
    const Eigen::Vector3d dir = seg.waypoints.back() - seg.waypoints[seg.waypoints.size() - 2];
    seg.end_x_m = end.point.x();
    seg.end_y_m = end.point.y();
    seg.end_z_m = g.HeightOnFace(end.face, end.point.x(), end.point.y());
    seg.end_yaw_rad = std::atan2(dir.y(), dir.x());
    segments.push_back(std::move(seg));
    from = end;
    from_arc = end_arc;
    k = end_k;
  }
  return segments;
}

}  // namespace terramesh::planning
