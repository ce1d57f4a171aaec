#include "common/planning/cost_model.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <new>

namespace terramesh::planning {
namespace {

// Closest point of the plan-view triangle (a, b, c) to p (Ericson, Real-Time Collision Detection
// §5.1.5), in 2-D.
Eigen::Vector2d ClosestPointOnTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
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

// Four doubles and their masks (GCC/Clang vector extensions): one AVX2 register, two SSE2 ones.
using V4 = double __attribute__((vector_size(32)));
using M4 = int64_t __attribute__((vector_size(32)));

// Moments about (cx, cy, cz) of the points of the runs; with `masked` only those with z <= z_top
// and (x - cx)^2 + (y - cy)^2 <= r2 (the definition's tests, on the same values as the
// reference). Summed four lanes at a time, so in another order than the reference (the results
// differ in the last bits; footprint_test.cpp bounds it). Each run must be readable three entries
// past its end (FootprintGrid pads its arrays; so does ComputeFootprint's scratch).
__attribute__((target_clones("avx2", "default"))) Moments SumRuns(const FootprintRun* runs,
                                                                  size_t count, double cx,
                                                                  double cy, double cz, double r2,
                                                                  double z_top, bool masked) {
  const V4 vcx = {cx, cx, cx, cx}, vcy = {cy, cy, cy, cy}, vcz = {cz, cz, cz, cz};
  const V4 vr2 = {r2, r2, r2, r2}, vtop = {z_top, z_top, z_top, z_top}, one = {1, 1, 1, 1};
  const M4 lane = {0, 1, 2, 3};
  V4 n = {0, 0, 0, 0}, sx = n, sy = n, sz = n, sxx = n, sxy = n, syy = n, sxz = n, syz = n;
  V4 szz = n;
  for (size_t q = 0; q < count; ++q) {
    const FootprintRun& run = runs[q];
    const auto len = static_cast<int64_t>(run.n);
    const M4 vlen = {len, len, len, len};
    for (int64_t i = 0; i < len; i += 4) {
      V4 x, y, z;
      std::memcpy(&x, run.x + i, sizeof(x));
      std::memcpy(&y, run.y + i, sizeof(y));
      std::memcpy(&z, run.z + i, sizeof(z));
      const M4 vi = {i, i, i, i};
      V4 dx = x - vcx, dy = y - vcy, dz = z - vcz;
      M4 in = lane + vi < vlen;
      if (masked) in &= (dx * dx + dy * dy <= vr2) & (z <= vtop);
      dx = reinterpret_cast<V4>(reinterpret_cast<M4>(dx) & in);
      dy = reinterpret_cast<V4>(reinterpret_cast<M4>(dy) & in);
      dz = reinterpret_cast<V4>(reinterpret_cast<M4>(dz) & in);
      n += reinterpret_cast<V4>(reinterpret_cast<M4>(one) & in);
      sx += dx, sy += dy, sz += dz;
      sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
      sxz += dx * dz, syz += dy * dz, szz += dz * dz;
    }
  }
  Moments m;
  m.n = (n[0] + n[1]) + (n[2] + n[3]);
  m.sx = (sx[0] + sx[1]) + (sx[2] + sx[3]);
  m.sy = (sy[0] + sy[1]) + (sy[2] + sy[3]);
  m.sz = (sz[0] + sz[1]) + (sz[2] + sz[3]);
  m.sxx = (sxx[0] + sxx[1]) + (sxx[2] + sxx[3]);
  m.sxy = (sxy[0] + sxy[1]) + (sxy[2] + sxy[3]);
  m.syy = (syy[0] + syy[1]) + (syy[2] + syy[3]);
  m.sxz = (sxz[0] + sxz[1]) + (sxz[2] + sxz[3]);
  m.syz = (syz[0] + syz[1]) + (syz[2] + syz[3]);
  m.szz = (szz[0] + szz[1]) + (szz[2] + szz[3]);
  return m;
}

// The extremes of the residuals (z - cz) - (a (x - cx) + b (y - cy) + c0) over the points
// SumRuns takes (same runs, same tests), folded into *lo and *hi (min and max: order-free).
__attribute__((target_clones("avx2", "default"))) void ResidualRange(
    const FootprintRun* runs, size_t count, double cx, double cy, double cz, double r2,
    double z_top, bool masked, double a, double b, double c0, double* lo, double* hi) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const V4 vcx = {cx, cx, cx, cx}, vcy = {cy, cy, cy, cy}, vcz = {cz, cz, cz, cz};
  const V4 vr2 = {r2, r2, r2, r2}, vtop = {z_top, z_top, z_top, z_top};
  const V4 va = {a, a, a, a}, vb = {b, b, b, b}, vc0 = {c0, c0, c0, c0};
  const V4 pinf = {kInf, kInf, kInf, kInf};
  const M4 lane = {0, 1, 2, 3};
  V4 vlo = pinf, vhi = -pinf;
  for (size_t q = 0; q < count; ++q) {
    const FootprintRun& run = runs[q];
    const auto len = static_cast<int64_t>(run.n);
    const M4 vlen = {len, len, len, len};
    for (int64_t i = 0; i < len; i += 4) {
      V4 x, y, z;
      std::memcpy(&x, run.x + i, sizeof(x));
      std::memcpy(&y, run.y + i, sizeof(y));
      std::memcpy(&z, run.z + i, sizeof(z));
      const M4 vi = {i, i, i, i};
      const V4 dx = x - vcx, dy = y - vcy;
      const V4 res = (z - vcz) - (va * dx + vb * dy + vc0);
      M4 in = lane + vi < vlen;
      if (masked) in &= (dx * dx + dy * dy <= vr2) & (z <= vtop);
      const V4 rlo = in ? res : pinf;
      const V4 rhi = in ? res : -pinf;
      vlo = rlo < vlo ? rlo : vlo;
      vhi = rhi > vhi ? rhi : vhi;
    }
  }
  *lo = std::min({*lo, vlo[0], vlo[1], vlo[2], vlo[3]});
  *hi = std::max({*hi, vhi[0], vhi[1], vhi[2], vhi[3]});
}

// The dense cells of the ranges [ranges[2i], ranges[2i + 1]) taken whole: centre within r of
// (cx, cy) and top under z_top. Adds their moments (about the grid's dense_origin) to *out and
// returns how many cells of the ranges are partly above z_top (their points are taken instead).
__attribute__((target_clones("avx2", "default"))) int64_t SumDense(
    const FootprintGrid::DenseArrays& s, const uint32_t* ranges, size_t count, double cx, double cy,
    double r2, double z_top, Moments* out) {
  const V4 vcx = {cx, cx, cx, cx}, vcy = {cy, cy, cy, cy};
  const V4 vr2 = {r2, r2, r2, r2}, vtop = {z_top, z_top, z_top, z_top};
  const M4 lane = {0, 1, 2, 3};
  V4 acc[10];
  for (V4& v : acc) v = V4{0, 0, 0, 0};
  M4 tall = {0, 0, 0, 0};
  for (size_t q = 0; q < count; ++q) {
    const auto b = static_cast<int64_t>(ranges[2 * q]), e = static_cast<int64_t>(ranges[2 * q + 1]);
    const M4 ve = {e, e, e, e};
    for (int64_t i = b; i < e; i += 4) {
      V4 x, y, top;
      std::memcpy(&x, s.cx + i, sizeof(x));
      std::memcpy(&y, s.cy + i, sizeof(y));
      std::memcpy(&top, s.zmax + i, sizeof(top));
      const M4 vi = {i, i, i, i};
      const M4 valid = lane + vi < ve;
      const M4 low = top <= vtop;
      tall -= valid & ~low;  // -1 a lane
      const V4 dx = x - vcx, dy = y - vcy;
      const M4 in = valid & low & (dx * dx + dy * dy <= vr2);
      for (size_t f = 0; f < 10; ++f) {
        V4 v;
        std::memcpy(&v, s.m[f] + i, sizeof(v));
        acc[f] += reinterpret_cast<V4>(reinterpret_cast<M4>(v) & in);
      }
    }
  }
  double sum[10];
  for (size_t f = 0; f < 10; ++f) sum[f] = (acc[f][0] + acc[f][1]) + (acc[f][2] + acc[f][3]);
  out->n += sum[0], out->sx += sum[1], out->sy += sum[2], out->sz += sum[3];
  out->sxx += sum[4], out->sxy += sum[5], out->syy += sum[6], out->sxz += sum[7];
  out->syz += sum[8], out->szz += sum[9];
  return tall[0] + tall[1] + tall[2] + tall[3];
}

// The step bounds of the dense cells SumDense takes: zmin - plane - rise and zmax - plane + rise,
// the plane a (x - cx) + b (y - cy) + c0 + cz at the cell centre, folded into *lo and *hi.
__attribute__((target_clones("avx2", "default"))) void DenseRange(
    const FootprintGrid::DenseArrays& s, const uint32_t* ranges, size_t count, double cx, double cy,
    double cz, double r2, double z_top, double a, double b, double c0, double rise, double* lo,
    double* hi) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const V4 vcx = {cx, cx, cx, cx}, vcy = {cy, cy, cy, cy}, vcz = {cz, cz, cz, cz};
  const V4 vr2 = {r2, r2, r2, r2}, vtop = {z_top, z_top, z_top, z_top};
  const V4 va = {a, a, a, a}, vb = {b, b, b, b}, vc0 = {c0, c0, c0, c0};
  const V4 vrise = {rise, rise, rise, rise}, pinf = {kInf, kInf, kInf, kInf};
  const M4 lane = {0, 1, 2, 3};
  V4 vlo = pinf, vhi = -pinf;
  for (size_t q = 0; q < count; ++q) {
    const auto rb = static_cast<int64_t>(ranges[2 * q]);
    const auto re = static_cast<int64_t>(ranges[2 * q + 1]);
    const M4 ve = {re, re, re, re};
    for (int64_t i = rb; i < re; i += 4) {
      V4 x, y, bottom, top;
      std::memcpy(&x, s.cx + i, sizeof(x));
      std::memcpy(&y, s.cy + i, sizeof(y));
      std::memcpy(&bottom, s.zmin + i, sizeof(bottom));
      std::memcpy(&top, s.zmax + i, sizeof(top));
      const M4 vi = {i, i, i, i};
      const V4 dx = x - vcx, dy = y - vcy;
      const M4 in = (lane + vi < ve) & (top <= vtop) & (dx * dx + dy * dy <= vr2);
      const V4 plane = va * dx + vb * dy + vc0;
      const V4 l = bottom - vcz - plane - vrise;
      const V4 h = top - vcz - plane + vrise;
      const V4 rl = in ? l : pinf;
      const V4 rh = in ? h : -pinf;
      vlo = rl < vlo ? rl : vlo;
      vhi = rh > vhi ? rh : vhi;
    }
  }
  *lo = std::min({*lo, vlo[0], vlo[1], vlo[2], vlo[3]});
  *hi = std::max({*hi, vhi[0], vhi[1], vhi[2], vhi[3]});
}

float RoundUp(double cost) {
  float c = static_cast<float>(cost);
  if (static_cast<double>(c) < cost) c = std::nextafter(c, std::numeric_limits<float>::infinity());
  return c;
}

}  // namespace

std::string_view ToString(FaceVerdict v) {
  switch (v) {
    case FaceVerdict::kUnknown:
      return "unknown";
    case FaceVerdict::kSafe:
      return "safe";
    case FaceVerdict::kDegenerate:
      return "degenerate";
    case FaceVerdict::kSlope:
      return "slope";
    case FaceVerdict::kTilt:
      return "footprint_tilt";
    case FaceVerdict::kStep:
      return "step";
    case FaceVerdict::kRoughness:
      return "roughness";
  }
  return "?";
}

CostModel::CostModel(const TerrainGraph& graph, CostProfile profile)
    : graph_(&graph), profile_(std::move(profile)) {
  const CostWeights& w = profile_.weights;
  h_distance_ = w.distance;
  // triangle_slope: each half-move lies in its face's plane, so d_f theta_f >= |dz| of that half.
  h_climb_ = w.slope + w.triangle_slope;
  verdict_.assign(static_cast<size_t>(graph.face_count()), FaceVerdict::kUnknown);
  bool flat = true;
  for (int32_t f = 0; f < graph.face_count() && flat; ++f) flat = graph.Degree(f) <= 3;
  if (flat) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    flat_.assign(static_cast<size_t>(graph.face_count()), FlatFace{{-1, -1, -1}, {nan, nan, nan}});
    for (int32_t f = 0; f < graph.face_count(); ++f) {
      int k = 0;
      for (uint32_t s = graph.row_start()[f]; s < graph.row_start()[f + 1]; ++s, ++k) {
        flat_[static_cast<size_t>(f)].neighbor[k] = static_cast<int32_t>(graph.column()[s]);
      }
    }
  }
  if (!flat) AllocateEdgeCaches();
  const auto faces = static_cast<size_t>(graph.face_count());
  footprint_ = std::unique_ptr<FootprintStats[], FootprintStorageFree>(
      std::allocator<FootprintStats>().allocate(faces), FootprintStorageFree{faces});
}

void CostModel::AllocateEdgeCaches() {
  edge_cost_.assign(static_cast<size_t>(graph_->edge_count()),
                    std::numeric_limits<float>::quiet_NaN());
  slot_cost_.assign(static_cast<size_t>(graph_->row_start()[graph_->face_count()]),
                    std::numeric_limits<float>::quiet_NaN());
}

double CostModel::MoveSlopeRad(int32_t e) const {
  const GraphEdge& ge = graph_->edge(e);
  const Eigen::Vector3d d = graph_->Centroid(ge.face_b) - graph_->Centroid(ge.face_a);
  return std::atan2(std::abs(d.z()), d.head<2>().norm());
}

FootprintStats CostModel::ComputeFootprint(int32_t f) const {
  const TerrainGraph& g = *graph_;
  const HardLimits& lim = profile_.limits;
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
  const double cx = c.x(), cy = c.y(), cz = c.z(), r2 = r * r;
  const TriangleMesh& mesh = g.mesh();
  // Vertex mode (fine meshes): the centre and every vertex in the disc, where a dense cell of the
  // index (>= 8 vertices in a 0.1 m cell, a scan near its scanner) whose centre is in the disc and
  // whose top is under the clearance counts as a whole. Face mode (fewer than kMinVertexPoints
  // vertices in the disc: faces larger than the footprint): every face overlapping the disc
  // contributes its vertices in the disc and its point nearest the centre.
  // The candidates are runs of the grid's arrays, kept by the definition's tests inside SumRuns
  // and ResidualRange (vertex mode), or the face mode's points in scratch_x_/y_/z_ (all kept).
  constexpr double kMinVertexPoints = 6;
  const FootprintGrid& grid = g.VertexGrid(std::min(0.1, 0.25 * r));
  vertex_grid_ = &grid;
  const double half_cell = 0.5 * grid.cell_m();
  std::vector<uint32_t>& dense = scratch_dense_;
  std::vector<FootprintRun>& runs = scratch_runs_;
  dense.clear();
  runs.clear();
  grid.ForEachInDisc(
      cx, cy, r,
      [&](const double* x, const double* y, const double* z, size_t count) {
        runs.push_back({x, y, z, count});
      },
      [&](uint32_t begin, uint32_t end) {
        dense.push_back(begin);
        dense.push_back(end);
      });
  // Dense cells: whole when their centre is in the disc and their top under the clearance, point
  // by point when partly above it.
  Moments cells;  // about grid.dense_origin()
  const size_t ranges = dense.size() / 2;
  if (ranges > 0 &&
      SumDense(grid.dense_soa(), dense.data(), ranges, cx, cy, r2, z_top, &cells) > 0) {
    for (size_t q = 0; q < ranges; ++q) {
      for (uint32_t d = dense[2 * q]; d < dense[2 * q + 1]; ++d) {
        const FootprintGrid::DenseCell& cell = grid.coarse_dense(d);
        if (cell.zmax > z_top) runs.push_back(grid.DensePoints(cell));
      }
    }
  }
  bool masked = true, centre = true;
  Moments m = SumRuns(runs.data(), runs.size(), cx, cy, cz, r2, z_top, true);
  m.n += 1;  // the centre (its moments about itself are 0)
  if (m.n + cells.n < kMinVertexPoints + 1) {
    cells = Moments();
    dense.clear();
    masked = centre = false;
    std::vector<int32_t>& vertex_ids = scratch_ids_;
    vertex_ids.clear();
    size_t k = 0;
    auto push = [&](double x, double y, double z) {
      if (k + 4 > scratch_x_.size()) {
        scratch_x_.resize(2 * k + 8);
        scratch_y_.resize(2 * k + 8);
        scratch_z_.resize(2 * k + 8);
      }
      scratch_x_[k] = x;
      scratch_y_[k] = y;
      scratch_z_[k] = z;
      ++k;
    };
    const Eigen::Vector2d c2 = c.head<2>();
    g.Grid().ForEachInBox(cx - r, cy - r, cx + r, cy + r, [&](int32_t h) {
      const Face& t = mesh.faces[static_cast<size_t>(h)];
      const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
      const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
      const Eigen::Vector3d& d = mesh.vertices[static_cast<size_t>(t[2])];
      if (std::min({a.z(), b.z(), d.z()}) > z_top) return;
      const Eigen::Vector2d q = ClosestPointOnTriangle(c2, a.head<2>(), b.head<2>(), d.head<2>());
      if ((q - c2).squaredNorm() > r2) return;
      ++st.faces;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d& v = mesh.vertices[static_cast<size_t>(t[static_cast<size_t>(i)])];
        if (v.z() <= z_top && (v.head<2>() - c2).squaredNorm() <= r2) {
          vertex_ids.push_back(t[static_cast<size_t>(i)]);
        }
      }
      const double zq = g.HeightOnFace(h, q.x(), q.y());
      if (zq <= z_top) push(q.x(), q.y(), zq);
    });
    std::sort(vertex_ids.begin(), vertex_ids.end());
    vertex_ids.erase(std::unique(vertex_ids.begin(), vertex_ids.end()), vertex_ids.end());
    for (int32_t v : vertex_ids) {
      const Eigen::Vector3d& p = mesh.vertices[static_cast<size_t>(v)];
      push(p.x(), p.y(), p.z());
    }
    push(0.0, 0.0, 0.0);  // the three entries past the end that SumRuns may read
    push(0.0, 0.0, 0.0);
    push(0.0, 0.0, 0.0);
    runs.clear();
    if (k > 3) runs.push_back({scratch_x_.data(), scratch_y_.data(), scratch_z_.data(), k - 3});
    m = SumRuns(runs.data(), runs.size(), cx, cy, cz, r2, z_top, false);
  }
  const Eigen::Vector3d& o = grid.dense_origin();
  if (cells.n > 0) m.AddShifted(cells, o.x() - cx, o.y() - cy, o.z() - cz);
  st.points = static_cast<int32_t>(m.n);

  // Least squares z = a x + b y + c0 (about the centre); the face's own plane when the points do
  // not span one (a footprint inside a single large face, collinear points).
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
  st.tilt_rad = static_cast<float>(fitted || std::abs(g.Normal(f).z()) > 1e-12
                                       ? std::atan(std::sqrt(a * a + b * b))
                                       : g.SlopeRad(f));
  // Step: exact over single points; over a dense cell, bounded by its z range against the plane
  // at the cell centre widened by the plane's rise across half a cell (conservative).
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (centre) lo = hi = -c0;  // the centre's residual
  ResidualRange(runs.data(), runs.size(), cx, cy, cz, r2, z_top, masked, a, b, c0, &lo, &hi);
  const double rise = (std::abs(a) + std::abs(b)) * half_cell;
  if (cells.n > 0) {
    DenseRange(grid.dense_soa(), dense.data(), dense.size() / 2, cx, cy, cz, r2, z_top, a, b, c0,
               rise, &lo, &hi);
  }
  st.step_m = m.n > 0 ? static_cast<float>(hi - lo) : 0.0f;
  const double ss = m.szz + a * a * m.sxx + b * b * m.syy + m.n * c0 * c0 - 2 * a * m.sxz -
                    2 * b * m.syz - 2 * c0 * m.sz + 2 * a * b * m.sxy + 2 * a * c0 * m.sx +
                    2 * b * c0 * m.sy;
  st.roughness_m = m.n > 0 ? static_cast<float>(std::sqrt(std::max(0.0, ss) / m.n)) : 0.0f;
  return st;
}

FaceVerdict CostModel::ComputeVerdict(int32_t f) {
  ++faces_computed_;
  const TerrainGraph& g = *graph_;
  const HardLimits& lim = profile_.limits;
  FaceVerdict v = FaceVerdict::kSafe;
  FootprintStats* slot = &footprint_[static_cast<size_t>(f)];
  // A degenerate face has slope pi/2 (TerrainGraph): its normal is read only then (one cache
  // miss fewer a face on a large map).
  constexpr double kHalfPi = 1.57079632679489661923;
  const double slope = g.SlopeRad(f);
  const bool degenerate =
      slope >= static_cast<double>(static_cast<float>(kHalfPi)) && g.Normal(f).squaredNorm() == 0.0;
  if (degenerate) {
    v = FaceVerdict::kDegenerate;
    new (slot) FootprintStats();
  } else if (slope > lim.max_slope_rad) {
    v = FaceVerdict::kSlope;
    new (slot) FootprintStats();
  } else {
    const FootprintStats st = ComputeFootprint(f);
    new (slot) FootprintStats(st);
    if (st.tilt_rad > lim.max_slope_rad) {
      v = FaceVerdict::kTilt;
    } else if (st.step_m > lim.max_step_m) {
      v = FaceVerdict::kStep;
    } else if (st.roughness_m > lim.max_roughness_m) {
      v = FaceVerdict::kRoughness;
    }
  }
  verdict_[static_cast<size_t>(f)] = v;
  return v;
}

float CostModel::MoveCost(int32_t e, int32_t face_a, int32_t face_b) {
  if (!Passable(face_a) || !Passable(face_b)) return kImpassable;
  const TerrainGraph& g = *graph_;
  const Eigen::Vector3d& ca = g.Centroid(face_a);
  const Eigen::Vector3d& cb = g.Centroid(face_b);
  const Eigen::Vector3d delta = cb - ca;
  const double d = delta.norm();
  const double theta = std::atan2(std::abs(delta.z()), delta.head<2>().norm());
  if (theta > profile_.limits.max_slope_rad) return kImpassable;
  const CostWeights& w = profile_.weights;
  double c = w.distance * d + w.slope * d * theta;
  if (w.triangle_slope > 0.0) {
    const Eigen::Vector3d m = g.EdgeMidpoint(e);
    c += w.triangle_slope *
         ((m - ca).norm() * g.SlopeRad(face_a) + (cb - m).norm() * g.SlopeRad(face_b));
  }
  if (w.altitude > 0.0) c += w.altitude * d * (0.5 * (ca.z() + cb.z()) - g.min_z_m());
  if (w.roughness > 0.0) {
    c += w.roughness * d * 0.5 *
         (static_cast<double>(footprint_[static_cast<size_t>(face_a)].roughness_m) +
          static_cast<double>(footprint_[static_cast<size_t>(face_b)].roughness_m));
  }
  return RoundUp(c);
}

float CostModel::ComputeEdgeCost(int32_t e) {
  if (edge_cost_.empty()) AllocateEdgeCaches();
  ++edges_computed_;
  const TerrainGraph& g = *graph_;
  const GraphEdge& ge = g.edge(e);
  const float cost = MoveCost(e, ge.face_a, ge.face_b);
  edge_cost_[static_cast<size_t>(e)] = cost;
  const auto& slots = g.EdgeSlots(e);
  slot_cost_[slots[0]] = cost;
  slot_cost_[slots[1]] = cost;
  if (!flat_.empty()) {
    for (const auto& [from, to] :
         {std::pair{ge.face_a, ge.face_b}, std::pair{ge.face_b, ge.face_a}}) {
      FlatFace& ff = flat_[static_cast<size_t>(from)];
      for (int k = 0; k < 3; ++k) {
        if (ff.neighbor[k] == to) ff.cost[k] = cost;
      }
    }
  }
  return cost;
}

float CostModel::MissingEdgeCost(int32_t e) {
  if (!flat_.empty()) {
    const TerrainGraph& g = *graph_;
    const int32_t f = g.edge(e).face_a;
    const auto k = static_cast<int>(g.EdgeSlots(e)[0] - g.row_start()[f]);
    const FlatFace& ff = flat_[static_cast<size_t>(f)];
    const float c = ff.cost[k];
    const int32_t h = ff.neighbor[k];
    if (!std::isnan(c) && ff.neighbor[(k + 1) % 3] != h && ff.neighbor[(k + 2) % 3] != h) {
      return edge_cost_[static_cast<size_t>(e)] = c;
    }
  }
  return ComputeEdgeCost(e);
}

// The searches' path: the cost goes into the two flat records only (edge_cost_ and slot_cost_
// copy it from there when asked, MissingEdgeCost), so a search touches no per-edge array.
float CostModel::ComputeFlatCost(int32_t f, int k) {
  FlatFace& ff = flat_[static_cast<size_t>(f)];
  const int32_t h = ff.neighbor[k];
  // Faces sharing two mesh edges (a fold): the edge EdgeBetween names, as ComputeEdgeCost does.
  if (ff.neighbor[(k + 1) % 3] == h || ff.neighbor[(k + 2) % 3] == h) {
    return ComputeEdgeCost(graph_->EdgeBetween(f, h));
  }
  ++edges_computed_;
  const TerrainGraph& g = *graph_;
  const int32_t e = profile_.weights.triangle_slope > 0.0
                        ? g.slot_edge()[g.row_start()[f] + static_cast<uint32_t>(k)]
                        : -1;
  const float cost = MoveCost(e, std::min(f, h), std::max(f, h));
  ff.cost[k] = cost;
  FlatFace& fh = flat_[static_cast<size_t>(h)];
  int kh = 0;
  while (fh.neighbor[kh] != f) ++kh;
  fh.cost[kh] = cost;
  return cost;
}

void CostModel::SetLandmarks(std::vector<int32_t> faces, std::vector<double> table) {
  TM_CHECK_EQ(table.size(), faces.size() * static_cast<size_t>(graph_->face_count()));
  landmark_faces_ = std::move(faces);
  landmark_table_ = std::move(table);
}

void CostModel::PrecomputeAll() {
  for (int32_t f = 0; f < graph_->face_count(); ++f) Verdict(f);
  for (int32_t e = 0; e < graph_->edge_count(); ++e) EdgeCost(e);
}

const std::vector<float>& CostModel::AllEdgeCosts() {
  for (int32_t e = 0; e < graph_->edge_count(); ++e) EdgeCost(e);
  return edge_cost_;
}

size_t CostModel::MemoryBytes() const {
  return edge_cost_.capacity() * sizeof(float) + slot_cost_.capacity() * sizeof(float) +
         flat_.capacity() * sizeof(FlatFace) + landmark_table_.capacity() * sizeof(double) +
         verdict_.capacity() * sizeof(FaceVerdict) +
         static_cast<size_t>(graph_->face_count()) * sizeof(FootprintStats);
}

}  // namespace terramesh::planning
