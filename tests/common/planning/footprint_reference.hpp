// The footprint, verdict and edge-cost computations of CostModel as they were before the
// first-plan speed work (commit 646c607), kept verbatim as free functions: the oracle that the
// faster CostModel must reproduce, the same points and verdicts, the statistics within rounding
// (footprint_test.cpp, and the bench BM_Verdicts_Speedup in tests/bench/planning). Header-only,
// test code.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/planning/cost_model.hpp"

namespace terramesh::planning::reference {

inline Eigen::Vector2d ClosestPointOnTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                              const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector2d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector2d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = va + vb + vc;
  if (denom == 0.0) return a;  // degenerate triangle
  return a + ab * (vb / denom) + ac * (vc / denom);
}

inline float RoundUp(double cost) {
  float c = static_cast<float>(cost);
  if (static_cast<double>(c) < cost) c = std::nextafter(c, std::numeric_limits<float>::infinity());
  return c;
}

inline FootprintStats ComputeFootprint(const TerrainGraph& g, const HardLimits& lim, int32_t f) {
  const Eigen::Vector3d& c = g.Centroid(f);
  FootprintStats st;
  const double r = lim.footprint_radius_m;
  if (r <= 0.0) {
    st.tilt_rad = static_cast<float>(g.SlopeRad(f));
    st.faces = 1;
    st.points = 3;
    return st;
  }
  const double z_top = c.z() + lim.clearance_m;
  const Eigen::Vector2d c2 = c.head<2>();
  const TriangleMesh& mesh = g.mesh();
  thread_local std::vector<Eigen::Vector3d> points;
  thread_local std::vector<const FootprintGrid::DenseCell*> cells;
  thread_local std::vector<int32_t> vertex_ids;
  points.clear();
  cells.clear();
  vertex_ids.clear();
  constexpr double kMinVertexPoints = 6;
  const FootprintGrid& grid = g.VertexGrid(std::min(0.1, 0.25 * r));
  const double half_cell = 0.5 * grid.cell_m();
  points.push_back(c);
  double n = 1;
  grid.ForEach(
      c.x() - r, c.y() - r, c.x() + r, c.y() + r,
      [&](int32_t v) {
        const Eigen::Vector3d& p = mesh.vertices[static_cast<size_t>(v)];
        if (p.z() <= z_top && (p.head<2>() - c2).squaredNorm() <= r * r) {
          points.push_back(p);
          n += 1;
        }
      },
      [&](const FootprintGrid::DenseCell& d) {
        if (d.zmax > z_top) return false;
        const double dx = d.cx - c.x(), dy = d.cy - c.y();
        if (dx * dx + dy * dy <= r * r) {
          cells.push_back(&d);
          n += d.moments.n;
        }
        return true;
      });
  if (n < kMinVertexPoints + 1) {
    points.clear();
    cells.clear();
    g.Grid().ForEachInBox(c.x() - r, c.y() - r, c.x() + r, c.y() + r, [&](int32_t h) {
      const Face& t = mesh.faces[static_cast<size_t>(h)];
      const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
      const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
      const Eigen::Vector3d& d = mesh.vertices[static_cast<size_t>(t[2])];
      if (std::min({a.z(), b.z(), d.z()}) > z_top) return;
      const Eigen::Vector2d q = ClosestPointOnTriangle(c2, a.head<2>(), b.head<2>(), d.head<2>());
      if ((q - c2).squaredNorm() > r * r) return;
      ++st.faces;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& v = mesh.vertices[static_cast<size_t>(t[static_cast<size_t>(k)])];
        if (v.z() <= z_top && (v.head<2>() - c2).squaredNorm() <= r * r) {
          vertex_ids.push_back(t[static_cast<size_t>(k)]);
        }
      }
      const double zq = g.HeightOnFace(h, q.x(), q.y());
      if (zq <= z_top) points.emplace_back(q.x(), q.y(), zq);
    });
    std::sort(vertex_ids.begin(), vertex_ids.end());
    vertex_ids.erase(std::unique(vertex_ids.begin(), vertex_ids.end()), vertex_ids.end());
    for (int32_t v : vertex_ids) points.push_back(mesh.vertices[static_cast<size_t>(v)]);
  }
  Moments m;
  for (const auto& p : points) m.Add(p.x() - c.x(), p.y() - c.y(), p.z() - c.z());
  for (const auto* d : cells)
    m.AddShifted(d->moments, d->cx - c.x(), d->cy - c.y(), d->zmin - c.z());
  st.points = static_cast<int32_t>(m.n);
  double a = 0.0, b = 0.0, c0 = 0.0;
  bool fitted = false;
  if (m.n >= 3) {
    const double mx = m.sx / m.n, my = m.sy / m.n, mz = m.sz / m.n;
    const double sxx = m.sxx - m.n * mx * mx, sxy = m.sxy - m.n * mx * my;
    const double syy = m.syy - m.n * my * my, sxz = m.sxz - m.n * mx * mz;
    const double syz = m.syz - m.n * my * mz;
    const double det = sxx * syy - sxy * sxy;
    if (det > 1e-9 * (sxx + syy) * (sxx + syy) && det > 0.0) {
      a = (syy * sxz - sxy * syz) / det;
      b = (sxx * syz - sxy * sxz) / det;
      c0 = mz - a * mx - b * my;
      fitted = true;
    }
  }
  if (!fitted) {
    const Eigen::Vector3d& nf = g.Normal(f);
    if (std::abs(nf.z()) > 1e-12) {
      a = -nf.x() / nf.z();
      b = -nf.y() / nf.z();
    }
  }
  st.tilt_rad = static_cast<float>(
      fitted || std::abs(g.Normal(f).z()) > 1e-12 ? std::atan(std::hypot(a, b)) : g.SlopeRad(f));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : points) {
    const double res = (p.z() - c.z()) - (a * (p.x() - c.x()) + b * (p.y() - c.y()) + c0);
    lo = std::min(lo, res);
    hi = std::max(hi, res);
  }
  const double rise = (std::abs(a) + std::abs(b)) * half_cell;
  for (const auto* d : cells) {
    const double plane = a * (d->cx - c.x()) + b * (d->cy - c.y()) + c0;
    lo = std::min(lo, d->zmin - c.z() - plane - rise);
    hi = std::max(hi, d->zmax - c.z() - plane + rise);
  }
  st.step_m = m.n > 0 ? static_cast<float>(hi - lo) : 0.0f;
  const double ss = m.szz + a * a * m.sxx + b * b * m.syy + m.n * c0 * c0 - 2 * a * m.sxz -
                    2 * b * m.syz - 2 * c0 * m.sz + 2 * a * b * m.sxy + 2 * a * c0 * m.sx +
                    2 * b * c0 * m.sy;
  st.roughness_m = m.n > 0 ? static_cast<float>(std::sqrt(std::max(0.0, ss) / m.n)) : 0.0f;
  return st;
}

// The verdict of face f; *st is its footprint (left default when the face fails before it).
inline FaceVerdict ComputeVerdict(const TerrainGraph& g, const HardLimits& lim, int32_t f,
                                  FootprintStats* st) {
  *st = FootprintStats();
  if (g.Normal(f).squaredNorm() == 0.0) return FaceVerdict::kDegenerate;
  if (g.SlopeRad(f) > lim.max_slope_rad) return FaceVerdict::kSlope;
  *st = ComputeFootprint(g, lim, f);
  if (st->tilt_rad > lim.max_slope_rad) return FaceVerdict::kTilt;
  if (st->step_m > lim.max_step_m) return FaceVerdict::kStep;
  if (st->roughness_m > lim.max_roughness_m) return FaceVerdict::kRoughness;
  return FaceVerdict::kSafe;
}

// The cost of edge e given every face's verdict and footprint.
inline float ComputeEdgeCost(const TerrainGraph& g, const CostProfile& profile,
                             const std::vector<FaceVerdict>& verdict,
                             const std::vector<FootprintStats>& footprint, int32_t e) {
  const GraphEdge& ge = g.edge(e);
  if (verdict[static_cast<size_t>(ge.face_a)] != FaceVerdict::kSafe ||
      verdict[static_cast<size_t>(ge.face_b)] != FaceVerdict::kSafe) {
    return CostModel::kImpassable;
  }
  const Eigen::Vector3d& ca = g.Centroid(ge.face_a);
  const Eigen::Vector3d& cb = g.Centroid(ge.face_b);
  const Eigen::Vector3d delta = cb - ca;
  const double d = delta.norm();
  const double theta = std::atan2(std::abs(delta.z()), delta.head<2>().norm());
  if (theta > profile.limits.max_slope_rad) return CostModel::kImpassable;
  const CostWeights& w = profile.weights;
  double c = w.distance * d + w.slope * d * theta;
  if (w.triangle_slope > 0.0) {
    const Eigen::Vector3d m = g.EdgeMidpoint(e);
    c += w.triangle_slope *
         ((m - ca).norm() * g.SlopeRad(ge.face_a) + (cb - m).norm() * g.SlopeRad(ge.face_b));
  }
  if (w.altitude > 0.0) c += w.altitude * d * (0.5 * (ca.z() + cb.z()) - g.min_z_m());
  if (w.roughness > 0.0) {
    c += w.roughness * d * 0.5 *
         (static_cast<double>(footprint[static_cast<size_t>(ge.face_a)].roughness_m) +
          static_cast<double>(footprint[static_cast<size_t>(ge.face_b)].roughness_m));
  }
  return RoundUp(c);
}

}  // namespace terramesh::planning::reference
