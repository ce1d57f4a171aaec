#include "common/terrain/quadric_decimation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "common/terrain/decimation_geometry.hpp"

namespace terramesh::terrain {
namespace {

using V3 = Eigen::Vector3d;
using internal::PointSegmentDistance2;
using internal::PointTriangleDistance2;

// The symmetric 4x4 quadric of GH97 Eq. (2): Q(x) = xᵀAx + 2bᵀx + c, summed over weighted
// planes n·x + d = 0; `area` accumulates the face areas (the normalisation of the cost).
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;
  double area = 0;

  void AddPlane(const V3& n, double d, double w) {
    a00 += w * n.x() * n.x();
    a01 += w * n.x() * n.y();
    a02 += w * n.x() * n.z();
    a11 += w * n.y() * n.y();
    a12 += w * n.y() * n.z();
    a22 += w * n.z() * n.z();
    b0 += w * n.x() * d;
    b1 += w * n.y() * d;
    b2 += w * n.z() * d;
    c += w * d * d;
  }
  void Add(const Quadric& q) {
    a00 += q.a00;
    a01 += q.a01;
    a02 += q.a02;
    a11 += q.a11;
    a12 += q.a12;
    a22 += q.a22;
    b0 += q.b0;
    b1 += q.b1;
    b2 += q.b2;
    c += q.c;
    area += q.area;
  }
  double Eval(const V3& p) const {
    const double x = p.x(), y = p.y(), z = p.z();
    return x * (a00 * x + 2.0 * (a01 * y + a02 * z + b0)) + y * (a11 * y + 2.0 * (a12 * z + b1)) +
           z * (a22 * z + 2.0 * b2) + c;
  }
  // The minimiser of Q (GH97 §4: A p = -b) when A is well conditioned.
  bool Minimiser(V3& p) const {
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22,
                 c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double tr = (a00 + a11 + a22) / 3.0;
    if (!(std::abs(det) > kConditioning * tr * tr * tr)) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12,
                 c22 = a00 * a11 - a01 * a01;
    const double inv = -1.0 / det;
    p = V3(inv * (c00 * b0 + c01 * b1 + c02 * b2), inv * (c01 * b0 + c11 * b1 + c12 * b2),
           inv * (c02 * b0 + c12 * b1 + c22 * b2));
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
  }
  // det(A) / (trace(A)/3)³ below this: ill-conditioned (a near-planar neighbourhood).
  static constexpr double kConditioning = 1e-6;
};

// Vertex flags.
constexpr uint8_t kBoundary = 1;  // on a boundary edge
constexpr uint8_t kFrozen = 4;    // non-manifold: untouched
constexpr uint8_t kDead = 8;      // collapsed into another vertex
constexpr uint8_t kMoved = 16;    // position differs from the input's
constexpr int kMaxStar = 48;      // faces around the two ends of a collapsed edge
// Weight of the edge-length term of the cost (docs/terrain.md: 1e-3 measured best on the 50k
// scan, RMS 0.85 -> 0.80 mm at the 24 % budget, and fewer triangles at the bound).
constexpr double kEdgeWeight = 1e-3;

class QuadricDecimator {
 public:
  QuadricDecimator(TriangleMesh& mesh, const DecimationConfig& cfg)
      : mesh_(mesh), F_(mesh.faces), cfg_(cfg) {
    const size_t nv = mesh.vertices.size(), nf = F_.size();
    origin_ = nv > 0 ? mesh.vertices.front() : V3::Zero();
    X_.resize(nv);
    for (size_t v = 0; v < nv; ++v) X_[v] = mesh.vertices[v] - origin_;
    P_ = X_;
    alive_.assign(nf, 1);
    flags_.assign(nv, 0);
    bmask_.assign(nf, 0);
    mark_.assign(nv, 0);
    cnt_.assign(nv, 0);
    lock_.assign(nv, -1);
    merged_.assign(nv, -2);
    slot_.assign(nf, -1);
    cand_cost_.assign(nv, std::numeric_limits<float>::infinity());
    cand_to_.assign(nv, -1);
    pt_head_.assign(nf, -1);
    face_err_.assign(nf, 0.0);
    pt_next_.assign(nv, -1);
    pt_err_.assign(nv, 0.0);
    pt_bnd_.assign(nv, 0);
    live_faces_ = static_cast<int64_t>(nf);
    eps2_ = cfg.max_error_m * cfg.max_error_m;
    cos_feature_ = std::cos(cfg.feature_angle_rad);
    cos_flip_ = std::cos(cfg.max_normal_change_rad);
  }

  DecimationResult Run() {
    DecimationResult r;
    const size_t nv = P_.size(), nf = F_.size();
    r.input_vertices = static_cast<int64_t>(nv);
    r.input_faces = static_cast<int64_t>(nf);
    BuildStars();
    Classify();
    InitQuadrics();
    AddFeaturePlanes();
    InitPoints();

    std::vector<int32_t> dirty(nv);
    for (size_t v = 0; v < nv; ++v) dirty[v] = static_cast<int32_t>(v);
    const int64_t target = cfg_.target_faces;
    std::vector<uint64_t> order;
    // Passes: the cheapest collapses first; a collapse locks the rings of its two ends for the
    // rest of the pass (their stars, costs and the stars below are then stale until rebuilt).
    const int32_t max_passes = 4 * cfg_.max_passes;
    for (int32_t pass = 0; pass < max_passes; ++pass) {
      if (target > 0 && live_faces_ <= target) break;
      if (pass > 0) BuildStars();
      std::sort(dirty.begin(), dirty.end());  // memory order
      for (int32_t v : dirty) Evaluate(v, pass - 1);
      dirty.clear();
      order.clear();
      for (size_t v = 0; v < nv; ++v) {
        if (cand_to_[v] < 0) continue;
        uint32_t bits = 0;
        std::memcpy(&bits, &cand_cost_[v], sizeof bits);
        order.push_back((static_cast<uint64_t>(bits) << 32) | static_cast<uint64_t>(v));
      }
      if (order.empty()) break;
      // With a budget: the cheapest collapses still needed (the ring locks let a fraction of
      // them through in one pass); without one, all in cost order.
      size_t k = order.size();
      if (target > 0) {
        const auto need = static_cast<size_t>((live_faces_ - target + 1) / 2);
        k = std::min(k, std::max<size_t>(need, 64));
        std::nth_element(order.begin(), order.begin() + static_cast<ptrdiff_t>(k - 1), order.end());
      }
      std::sort(order.begin(), order.begin() + static_cast<ptrdiff_t>(k));
      int64_t done = 0;
      for (size_t i = 0; i < k; ++i) {
        if (target > 0 && live_faces_ <= target) break;
        const auto v = static_cast<int32_t>(order[i] & 0xffffffffu);
        const int32_t w = cand_to_[static_cast<size_t>(v)];
        if (w < 0 || lock_[static_cast<size_t>(v)] == pass || lock_[static_cast<size_t>(w)] == pass)
          continue;
        const int why = TryCollapse(v, w, pass, dirty);
        if (why == 0) {
          ++done;
          continue;
        }
        if (why == 1) ++rejected_topology_;
        if (why == 2) ++rejected_flip_;
        if (why == 3) ++rejected_error_;
        cand_to_[static_cast<size_t>(v)] = -1;  // until its neighbourhood changes
      }
      r.removed_vertices += done;
      r.passes = pass + 1;
      if (done == 0) break;
    }
    r.rejected_topology = rejected_topology_;
    r.rejected_flip = rejected_flip_;
    r.rejected_error = rejected_error_;
    for (size_t v = 0; v < nv; ++v)
      r.max_vertex_error_m = std::max(r.max_vertex_error_m, pt_err_[v]);

    for (size_t v = 0; v < nv; ++v) {
      if (flags_[v] & kMoved) mesh_.vertices[v] = P_[v] + origin_;
    }
    const bool has_source = mesh_.face_source.size() == nf;
    size_t w = 0;
    for (size_t f = 0; f < nf; ++f) {
      if (!alive_[f]) continue;
      F_[w] = F_[f];
      if (has_source) mesh_.face_source[w] = mesh_.face_source[f];
      ++w;
    }
    F_.resize(w);
    if (has_source) mesh_.face_source.resize(w);
    RemoveUnreferencedVertices(mesh_);
    r.output_faces = static_cast<int64_t>(mesh_.faces.size());
    r.output_vertices = static_cast<int64_t>(mesh_.vertices.size());
    return r;
  }

 private:
  // Live faces around each vertex, CSR.
  void BuildStars() {
    const size_t nv = P_.size();
    off_.assign(nv + 1, 0);
    for (size_t f = 0; f < F_.size(); ++f) {
      if (!alive_[f]) continue;
      for (int32_t v : F_[f]) ++off_[static_cast<size_t>(v) + 1];
    }
    for (size_t v = 0; v < nv; ++v) off_[v + 1] += off_[v];
    adj_.resize(static_cast<size_t>(off_[nv]));
    fill_.assign(off_.begin(), off_.end() - 1);
    for (size_t f = 0; f < F_.size(); ++f) {
      if (!alive_[f]) continue;
      for (int32_t v : F_[f])
        adj_[static_cast<size_t>(fill_[static_cast<size_t>(v)]++)] = static_cast<int32_t>(f);
    }
  }
  const int32_t* StarBegin(int32_t v) const { return adj_.data() + off_[static_cast<size_t>(v)]; }
  const int32_t* StarEnd(int32_t v) const { return adj_.data() + off_[static_cast<size_t>(v) + 1]; }
  static int CornerOf(const Face& f, int32_t v) { return f[0] == v ? 0 : (f[1] == v ? 1 : 2); }
  static bool Has(const Face& f, int32_t v) { return f[0] == v || f[1] == v || f[2] == v; }

  V3 RawNormal(const Face& f) const {
    const V3& a = P_[static_cast<size_t>(f[0])];
    return (P_[static_cast<size_t>(f[1])] - a).cross(P_[static_cast<size_t>(f[2])] - a);
  }

  // Boundary edges (bmask_), boundary / feature / non-manifold vertices, reference normals.
  void Classify() {
    const size_t nv = P_.size(), nf = F_.size();
    ref_normal_.resize(nf);
    for (size_t f = 0; f < nf; ++f) {
      const V3 n = RawNormal(F_[f]);
      const double len = n.norm();
      ref_normal_[f] = len > 0.0 ? V3(n / len) : V3::Zero();
    }
    std::vector<uint8_t> bout(nv, 0), bin(nv, 0);
    for (size_t f = 0; f < nf; ++f) {
      const Face& t = F_[f];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        for (int32_t v : t) flags_[static_cast<size_t>(v)] |= kFrozen;
        continue;
      }
      for (size_t k = 0; k < 3; ++k) {
        const int32_t a = t[k], b = t[(k + 1) % 3];
        int opposite = 0, same = 0;
        int32_t g_opp = -1;
        for (const int32_t* it = StarBegin(a); it != StarEnd(a); ++it) {
          const auto g = static_cast<size_t>(*it);
          if (g == f) continue;
          const Face& u = F_[g];
          const int j = CornerOf(u, a);
          if (u[static_cast<size_t>((j + 2) % 3)] == b) {
            ++opposite;
            g_opp = *it;
          }
          if (u[static_cast<size_t>((j + 1) % 3)] == b) ++same;
        }
        if (opposite == 0 && same == 0) {
          bmask_[f] = static_cast<uint8_t>(bmask_[f] | (1u << k));
          ++bout[static_cast<size_t>(a)];
          ++bin[static_cast<size_t>(b)];
        } else if (opposite > 1 || same > 0) {
          flags_[static_cast<size_t>(a)] |= kFrozen;
          flags_[static_cast<size_t>(b)] |= kFrozen;
        } else if (cfg_.preserve_features &&
                   ref_normal_[f].dot(ref_normal_[static_cast<size_t>(g_opp)]) < cos_feature_) {
          if (static_cast<int32_t>(f) < g_opp)
            features_.push_back({a, b, static_cast<int32_t>(f), g_opp});
        }
      }
    }
    for (size_t v = 0; v < nv; ++v) {
      if (bout[v] == 0 && bin[v] == 0) continue;
      if (bout[v] == 1 && bin[v] == 1) {
        flags_[v] |= kBoundary;
      } else {
        flags_[v] |= kFrozen;  // two fans meet here
      }
    }
    for (size_t v = 0; v < nv; ++v) {
      if (off_[v] == off_[v + 1]) flags_[v] |= kFrozen;  // no face
    }
  }

  // GH97 §5: per vertex, the area-weighted planes of its faces; boundary edges add a plane
  // perpendicular to their face through them, weighted boundary_weight · |e|² (GH97 §6).
  void InitQuadrics() {
    Q_.assign(P_.size(), Quadric{});
    for (size_t f = 0; f < F_.size(); ++f) {
      const Face& t = F_[f];
      const V3 raw = RawNormal(t);
      const double len = raw.norm();
      if (!(len > 0.0)) continue;
      const V3 n = raw / len;
      const double area = 0.5 * len;
      const double d = -n.dot(P_[static_cast<size_t>(t[0])]);
      for (int32_t v : t) {
        Q_[static_cast<size_t>(v)].AddPlane(n, d, area);
        Q_[static_cast<size_t>(v)].area += area;
      }
      if (bmask_[f] == 0) continue;
      for (size_t k = 0; k < 3; ++k) {
        if (!(bmask_[f] & (1u << k))) continue;
        const V3& a = P_[static_cast<size_t>(t[k])];
        const V3& b = P_[static_cast<size_t>(t[(k + 1) % 3])];
        const V3 e = b - a;
        const V3 m = e.cross(n);
        const double ml = m.norm();
        if (!(ml > 0.0)) continue;
        const V3 mu = m / ml;
        const double w = cfg_.boundary_weight * e.squaredNorm();
        Q_[static_cast<size_t>(t[k])].AddPlane(mu, -mu.dot(a), w);
        Q_[static_cast<size_t>(t[(k + 1) % 3])].AddPlane(mu, -mu.dot(a), w);
      }
    }
  }

  // Feature edges: a plane through the edge perpendicular to the mean of its two faces'
  // normals, weighted like a boundary plane, keeps merged vertices on the crease.
  void AddFeaturePlanes() {
    for (const auto& e : features_) {
      const V3& a = P_[static_cast<size_t>(e[0])];
      const V3 d = P_[static_cast<size_t>(e[1])] - a;
      const V3 m =
          d.cross(ref_normal_[static_cast<size_t>(e[2])] + ref_normal_[static_cast<size_t>(e[3])]);
      const double ml = m.norm();
      if (!(ml > 0.0)) continue;
      const V3 mu = m / ml;
      const double w = cfg_.boundary_weight * d.squaredNorm();
      Q_[static_cast<size_t>(e[0])].AddPlane(mu, -mu.dot(a), w);
      Q_[static_cast<size_t>(e[1])].AddPlane(mu, -mu.dot(a), w);
    }
  }

  // Every input vertex starts attached to one of its faces (distance 0); a boundary vertex to
  // a face whose boundary edge it is on.
  void InitPoints() {
    for (size_t v = 0; v < P_.size(); ++v) {
      if (off_[v] == off_[v + 1]) continue;
      int32_t home = *StarBegin(static_cast<int32_t>(v));
      if (flags_[v] & kBoundary) {
        pt_bnd_[v] = 1;
        for (const int32_t* it = StarBegin(static_cast<int32_t>(v));
             it != StarEnd(static_cast<int32_t>(v)); ++it) {
          const auto f = static_cast<size_t>(*it);
          const auto k = static_cast<unsigned>(CornerOf(F_[f], static_cast<int32_t>(v)));
          if (bmask_[f] & ((1u << k) | (1u << ((k + 2) % 3)))) home = *it;
        }
      }
      pt_next_[v] = pt_head_[static_cast<size_t>(home)];
      pt_head_[static_cast<size_t>(home)] = static_cast<int32_t>(v);
    }
  }

  // Where the merged vertex of edge vw goes (and which id it keeps); false when the edge may
  // not collapse.
  bool Placement(int32_t v, int32_t w, bool boundary_edge, const Quadric& q, V3& p,
                 int32_t& keep) const {
    const uint8_t fv = flags_[static_cast<size_t>(v)], fw = flags_[static_cast<size_t>(w)];
    if ((fv | fw) & (kFrozen | kDead)) return false;
    const bool bv = fv & kBoundary, bw = fw & kBoundary;
    if (bv && bw) {
      if (!boundary_edge) return false;  // would pinch two boundaries together
    } else if (bv) {
      return At(v, p, keep);  // an interior vertex joins the boundary where it is
    } else if (bw) {
      return At(w, p, keep);
    }
    keep = v;
    p = Optimal(q, P_[static_cast<size_t>(v)], P_[static_cast<size_t>(w)]);
    return true;
  }
  bool At(int32_t v, V3& p, int32_t& keep) const {
    p = P_[static_cast<size_t>(v)];
    keep = v;
    return true;
  }
  // The quadric's minimiser when well conditioned and within |vw| of the edge's midpoint; else
  // the minimum of Q on the segment vw (Q is a parabola there, fixed by its values at v, w and
  // the midpoint).
  static V3 Optimal(const Quadric& q, const V3& a, const V3& b) {
    const V3 mid = 0.5 * (a + b);
    V3 p;
    if (q.Minimiser(p) && (p - mid).squaredNorm() <= (b - a).squaredNorm()) return p;
    const double q0 = q.Eval(a), q1 = q.Eval(b), qm = q.Eval(mid);
    const double alpha = 2.0 * (q0 + q1) - 4.0 * qm, beta = 4.0 * qm - 3.0 * q0 - q1;
    double t = q0 <= q1 ? 0.0 : 1.0;
    if (alpha > 0.0) t = std::clamp(-beta / (2.0 * alpha), 0.0, 1.0);
    return a + t * (b - a);
  }

  // The cheapest edge of v (cand_to_ / cand_cost_), by the normalised quadric error. When v
  // only lies in the ring of vertices merged in pass `merged_in` and its own cheapest edge is
  // intact, only the edges to those vertices changed: they alone are evaluated.
  void Evaluate(int32_t v, int32_t merged_in) {
    const auto vi = static_cast<size_t>(v);
    if (flags_[vi] & (kFrozen | kDead)) {
      cand_to_[vi] = -1;
      return;
    }
    const int32_t old = cand_to_[vi];
    const bool partial = merged_[vi] != merged_in && old >= 0 &&
                         !(flags_[static_cast<size_t>(old)] & kDead) &&
                         merged_[static_cast<size_t>(old)] != merged_in;
    double best = std::numeric_limits<double>::infinity();
    if (partial) {
      best = static_cast<double>(cand_cost_[vi]);
    } else {
      cand_to_[vi] = -1;
    }
    ++stamp_;
    ring_.clear();
    for (const int32_t* it = StarBegin(v); it != StarEnd(v); ++it) {
      const Face& t = F_[static_cast<size_t>(*it)];
      const int k = CornerOf(t, v);
      for (int32_t x : {t[static_cast<size_t>((k + 1) % 3)], t[static_cast<size_t>((k + 2) % 3)]}) {
        const auto xi = static_cast<size_t>(x);
        if (mark_[xi] != stamp_) {
          mark_[xi] = stamp_;
          cnt_[xi] = 0;
          if (!partial || merged_[xi] == merged_in) ring_.push_back(x);
        }
        ++cnt_[xi];
      }
    }
    for (int32_t x : ring_) {
      if (flags_[static_cast<size_t>(x)] & (kFrozen | kDead)) continue;
      Quadric q = Q_[vi];
      q.Add(Q_[static_cast<size_t>(x)]);
      V3 p;
      int32_t keep = 0;
      if (!Placement(v, x, cnt_[static_cast<size_t>(x)] == 1, q, p, keep)) continue;
      // GH97's area-weighted error orders the collapses; a collapse whose mean squared plane
      // distance exceeds the bound² would not pass the bound.
      double cost = std::max(0.0, q.Eval(p));
      if (!(cost <= eps2_ * q.area)) continue;
      // A small edge-length term, kEdgeWeight · A · |vw|² (area · m², as Q), prefers short edges
      // among near-equal costs and keeps triangles compact (cf. Lindstrom–Turk's shape cost).
      cost += kEdgeWeight * q.area * (P_[vi] - P_[static_cast<size_t>(x)]).squaredNorm();
      if (cost < best) {
        best = cost;
        cand_to_[vi] = x;
      }
    }
    if (cand_to_[vi] >= 0) cand_cost_[vi] = static_cast<float>(best);
  }

  // Collapses edge vw; 0 on success, else the reason it was refused (1 topology, 2 flip or
  // degenerate face, 3 the error bound).
  int TryCollapse(int32_t v, int32_t w, int32_t pass, std::vector<int32_t>& dirty) {
    const int32_t *sv0 = StarBegin(v), *sv1 = StarEnd(v), *sw0 = StarBegin(w), *sw1 = StarEnd(w);
    if ((sv1 - sv0) + (sw1 - sw0) > kMaxStar) return 1;
    shared_.clear();
    for (const int32_t* it = sv0; it != sv1; ++it) {
      if (Has(F_[static_cast<size_t>(*it)], w)) shared_.push_back(*it);
    }
    const size_t ns = shared_.size();
    if (ns == 0 || ns > 2) return 1;
    // Link condition (Dey et al.): ring(v) ∩ ring(w) = the vertices opposite edge vw.
    stamp_ += 2;
    for (const int32_t* it = sv0; it != sv1; ++it) {
      for (int32_t x : F_[static_cast<size_t>(*it)]) mark_[static_cast<size_t>(x)] = stamp_;
    }
    size_t common = 0;
    for (const int32_t* it = sw0; it != sw1; ++it) {
      for (int32_t x : F_[static_cast<size_t>(*it)]) {
        const auto xi = static_cast<size_t>(x);
        if (x != v && x != w && mark_[xi] == stamp_) {
          ++common;
          mark_[xi] = stamp_ + 1;
        }
      }
    }
    ++stamp_;  // stamp_ + 1 was used above
    if (common != ns) return 1;
    Quadric q = Q_[static_cast<size_t>(v)];
    q.Add(Q_[static_cast<size_t>(w)]);
    V3 p;
    int32_t keep = 0;
    if (!Placement(v, w, ns == 1, q, p, keep)) return 1;

    // The new faces: v's and w's faces without edge vw, with p for v and w. None may flip
    // (normal within max_normal_change_rad of its current one and of its input face's) or
    // degenerate.
    new_.clear();
    for (const int32_t* it = sv0; it != sv1; ++it) {
      if (!Has(F_[static_cast<size_t>(*it)], w)) new_.push_back(*it);
    }
    for (const int32_t* it = sw0; it != sw1; ++it) {
      if (!Has(F_[static_cast<size_t>(*it)], v)) new_.push_back(*it);
    }
    if (new_.empty()) return 1;
    old_.assign(new_.begin(), new_.end());
    old_.insert(old_.end(), shared_.begin(), shared_.end());
    new_c_.resize(new_.size());
    new_k_.resize(new_.size());
    for (size_t i = 0; i < new_.size(); ++i) {
      const int32_t f = new_[i];
      const Face& t = F_[static_cast<size_t>(f)];
      const int k = CornerOf(t, Has(t, v) ? v : w);
      const V3& pa = P_[static_cast<size_t>(t[static_cast<size_t>((k + 1) % 3)])];
      const V3& pb = P_[static_cast<size_t>(t[static_cast<size_t>((k + 2) % 3)])];
      // Corners in the face's order, the merged vertex (corner k) at p.
      new_k_[i] = static_cast<uint8_t>(k);
      new_c_[i][static_cast<size_t>(k)] = p;
      new_c_[i][static_cast<size_t>((k + 1) % 3)] = pa;
      new_c_[i][static_cast<size_t>((k + 2) % 3)] = pb;
      const V3 mnew = (pa - p).cross(pb - p);
      const double l2 = mnew.squaredNorm();
      if (!(l2 > 1e-20 * (pa - p).squaredNorm() * (pb - p).squaredNorm())) return 2;
      const V3 mold = RawNormal(t);
      if (mnew.dot(mold) < cos_flip_ * std::sqrt(l2 * mold.squaredNorm())) return 2;
      if (mnew.dot(ref_normal_[static_cast<size_t>(f)]) < cos_flip_ * std::sqrt(l2)) return 2;
    }
    // Boundary bits of the new faces' edges at the merged vertex: an edge (m, x) is a boundary
    // edge when one new face has it.
    ++stamp_;
    for (int32_t f : new_) {
      const Face& t = F_[static_cast<size_t>(f)];
      const int k = CornerOf(t, Has(t, v) ? v : w);
      for (int32_t x : {t[static_cast<size_t>((k + 1) % 3)], t[static_cast<size_t>((k + 2) % 3)]}) {
        const auto xi = static_cast<size_t>(x);
        if (mark_[xi] != stamp_) {
          mark_[xi] = stamp_;
          cnt_[xi] = 0;
        }
        ++cnt_[xi];
      }
    }
    new_mask_.resize(new_.size());
    for (size_t i = 0; i < new_.size(); ++i) {
      const int32_t f = new_[i];
      slot_[static_cast<size_t>(f)] = static_cast<int32_t>(i);
      const Face& t = F_[static_cast<size_t>(f)];
      const auto k = static_cast<unsigned>(CornerOf(t, Has(t, v) ? v : w));
      const int32_t x1 = t[(k + 1) % 3], x2 = t[(k + 2) % 3];
      unsigned mask = bmask_[static_cast<size_t>(f)] & (1u << ((k + 1) % 3));
      if (cnt_[static_cast<size_t>(x1)] > 2 || cnt_[static_cast<size_t>(x2)] > 2) {
        ClearSlots();
        return 1;
      }
      if (cnt_[static_cast<size_t>(x1)] == 1) mask |= 1u << k;
      if (cnt_[static_cast<size_t>(x2)] == 1) mask |= 1u << ((k + 2) % 3);
      new_mask_[i] = static_cast<uint8_t>(mask);
    }

    // The other direction, estimated as Decimate does: each new face's centroid and the
    // midpoints of its edges at the merged vertex, against the faces they replace (each with its
    // own estimate face_err_), within max_error_m.
    new_err_.resize(new_.size());
    old_c_.resize(old_.size());
    old_e_.resize(old_.size());
    for (size_t j = 0; j < old_.size(); ++j) {
      const Face& u = F_[static_cast<size_t>(old_[j])];
      for (size_t k = 0; k < 3; ++k) old_c_[j][k] = P_[static_cast<size_t>(u[k])];
      old_e_[j] = face_err_[static_cast<size_t>(old_[j])];
    }
    for (size_t i = 0; i < new_.size(); ++i) {
      const auto& c = new_c_[i];
      const auto k = static_cast<size_t>(new_k_[i]);
      const V3 samples[3] = {(c[0] + c[1] + c[2]) / 3.0, 0.5 * (p + c[(k + 1) % 3]),
                             0.5 * (p + c[(k + 2) % 3])};
      double worst = face_err_[static_cast<size_t>(new_[i])];
      for (const V3& x : samples) {
        double best = std::numeric_limits<double>::infinity();
        const size_t n = old_.size();
        for (size_t jj = 0; jj < n; ++jj) {
          const size_t j = (jj + i) % n;  // the face it replaces first
          const double e = old_e_[j];
          if (e >= best) continue;
          const auto& u = old_c_[j];
          const double d = std::sqrt(PointTriangleDistance2(x, u[0], u[1], u[2])) + e;
          best = std::min(best, d);
          if (best <= 0.5 * cfg_.max_error_m) break;
        }
        worst = std::max(worst, best);
      }
      if (worst > cfg_.max_error_m) {
        ClearSlots();
        return 3;
      }
      new_err_[i] = worst;
    }

    // The bound: every input vertex attached to a changed face within max_error_m of a new face
    // (a boundary input vertex: of a new boundary edge). Each is tried first on the face it was
    // on, and accepted at once within half the bound.
    pts_.clear();
    choice_.clear();
    dist_.clear();
    auto gather = [&](const int32_t* b, const int32_t* e, int32_t skip_with) {
      for (const int32_t* it = b; it != e; ++it) {
        const auto f = static_cast<size_t>(*it);
        if (skip_with >= 0 && Has(F_[f], skip_with)) continue;
        for (int32_t qv = pt_head_[f]; qv >= 0; qv = pt_next_[static_cast<size_t>(qv)]) {
          pts_.push_back(qv);
          choice_.push_back(slot_[f]);
        }
      }
    };
    gather(sv0, sv1, -1);
    gather(sw0, sw1, v);
    for (size_t i = 0; i < pts_.size(); ++i) {
      const auto qi = static_cast<size_t>(pts_[i]);
      const V3& x = X_[qi];
      const bool bnd = pt_bnd_[qi] != 0;
      const int start = std::max(0, choice_[i]);
      int best = -1;
      double best_d2 = eps2_;
      const int n = static_cast<int>(new_.size());
      for (int jj = 0; jj < n; ++jj) {
        const int j = (start + jj) % n;
        const auto& c = new_c_[static_cast<size_t>(j)];
        double d2 = std::numeric_limits<double>::infinity();
        if (bnd) {
          const unsigned mask = new_mask_[static_cast<size_t>(j)];
          for (size_t k = 0; k < 3; ++k) {
            if (mask & (1u << k)) d2 = std::min(d2, PointSegmentDistance2(x, c[k], c[(k + 1) % 3]));
          }
        } else {
          d2 = PointTriangleDistance2(x, c[0], c[1], c[2]);
        }
        if (d2 <= best_d2) {
          best_d2 = d2;
          best = j;
          if (d2 <= 0.25 * eps2_) break;
        }
      }
      if (best < 0) {
        ClearSlots();
        return 3;
      }
      choice_[i] = best;
      dist_.push_back(std::sqrt(best_d2));
    }

    // Commit.
    const int32_t other = keep == v ? w : v;
    for (int32_t f : shared_) {
      alive_[static_cast<size_t>(f)] = 0;
      pt_head_[static_cast<size_t>(f)] = -1;
      --live_faces_;
    }
    for (size_t i = 0; i < new_.size(); ++i) {
      const auto f = static_cast<size_t>(new_[i]);
      Face& t = F_[f];
      for (int32_t& x : t) {
        if (x == other) x = keep;
      }
      bmask_[f] = new_mask_[i];
      face_err_[f] = new_err_[i];
      pt_head_[f] = -1;
      slot_[f] = -1;
    }
    for (size_t i = 0; i < pts_.size(); ++i) {
      const auto f = static_cast<size_t>(new_[static_cast<size_t>(choice_[i])]);
      const int32_t qv = pts_[i];
      pt_next_[static_cast<size_t>(qv)] = pt_head_[f];
      pt_head_[f] = qv;
      pt_err_[static_cast<size_t>(qv)] = dist_[i];
    }
    const auto ki = static_cast<size_t>(keep), oi = static_cast<size_t>(other);
    if (P_[ki] != p) {
      P_[ki] = p;
      flags_[ki] |= kMoved;
    }
    Q_[ki] = q;
    flags_[ki] = static_cast<uint8_t>(flags_[ki] | (flags_[oi] & kBoundary));
    flags_[oi] |= kDead;
    merged_[ki] = pass;
    cand_to_[oi] = -1;
    for (size_t i = 0; i < new_.size(); ++i) {
      for (int32_t x : F_[static_cast<size_t>(new_[i])]) {
        if (lock_[static_cast<size_t>(x)] != pass) {
          lock_[static_cast<size_t>(x)] = pass;
          dirty.push_back(x);
        }
      }
    }
    for (int32_t f : shared_) {
      for (int32_t x : F_[static_cast<size_t>(f)]) {
        if (lock_[static_cast<size_t>(x)] != pass) {
          lock_[static_cast<size_t>(x)] = pass;
          dirty.push_back(x);
        }
      }
    }
    return 0;
  }
  void ClearSlots() {
    for (int32_t f : new_) slot_[static_cast<size_t>(f)] = -1;
  }

  TriangleMesh& mesh_;
  std::vector<Face>& F_;
  const DecimationConfig& cfg_;
  V3 origin_;
  std::vector<V3> X_;  // input positions, relative to origin_
  std::vector<V3> P_;  // current positions, relative to origin_
  std::vector<Quadric> Q_;
  std::vector<V3> ref_normal_;  // unit normal of each input face (faces keep their id)
  std::vector<char> alive_;
  std::vector<uint8_t> flags_, bmask_;  // bmask_ bit k: edge (t[k], t[k+1]) is a boundary edge
  std::vector<int32_t> off_, fill_, adj_;
  std::vector<int32_t> mark_, cnt_, lock_, slot_;
  std::vector<std::array<int32_t, 4>> features_;  // feature edges (a, b) and their faces
  std::vector<int32_t> merged_;  // the pass in which the vertex last absorbed another
  int32_t stamp_ = 0;
  std::vector<float> cand_cost_;
  std::vector<int32_t> cand_to_;
  std::vector<int32_t> pt_head_, pt_next_;  // input vertices attached to each face
  std::vector<double> pt_err_;
  std::vector<uint8_t> pt_bnd_;
  std::vector<int32_t> ring_, shared_, new_, old_, pts_, choice_;
  std::vector<uint8_t> new_mask_, new_k_;
  std::vector<double> dist_, new_err_, old_e_;
  std::vector<std::array<V3, 3>> new_c_, old_c_;  // corners of the new and the replaced faces
  // Per face: an estimate of its largest distance from the input surface (see TryCollapse).
  std::vector<double> face_err_;
  int64_t live_faces_ = 0;
  double eps2_ = 0.0, cos_feature_ = 0.0, cos_flip_ = 0.0;
  int64_t rejected_topology_ = 0, rejected_flip_ = 0, rejected_error_ = 0;
};

}  // namespace

Result<DecimationResult> DecimateQuadric(TriangleMesh& mesh, const DecimationConfig& config) {
  TM_RETURN_IF_ERROR(config.Validate());
  TM_RETURN_IF_ERROR(mesh.Validate());
  if (mesh.vertices.size() > static_cast<size_t>(INT32_MAX / 4)) {
    return InvalidArgument("decimation: too many vertices (" +
                           std::to_string(mesh.vertices.size()) + ")");
  }
  QuadricDecimator d(mesh, config);
  return d.Run();
}

}  // namespace terramesh::terrain
