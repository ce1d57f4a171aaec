#include "common/terrain/decimation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/terrain/decimation_geometry.hpp"
#include "common/terrain/quadric_decimation.hpp"

namespace terramesh::terrain {
namespace {

using V3 = Eigen::Vector3d;

using internal::PointTriangleDistance2;

// Squared distance from p to the line through a and b.
double PointLineDistance2(const V3& p, const V3& a, const V3& b) {
  const V3 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 <= 0.0) return (p - a).squaredNorm();
  return d.cross(p - a).squaredNorm() / len2;
}

constexpr int kMaxDegree = 32;

class Decimator {
 public:
  Decimator(TriangleMesh& mesh, const DecimationConfig& cfg)
      : mesh_(mesh), P_(mesh.vertices), F_(mesh.faces), cfg_(cfg) {
    const size_t nv = P_.size(), nf = F_.size();
    alive_.assign(nf, 1);
    head_.assign(nv, -1);
    next_.assign(3 * nf, -1);
    for (size_t f = nf; f-- > 0;) {
      for (int k = 2; k >= 0; --k) {
        const auto v = static_cast<size_t>(F_[f][static_cast<size_t>(k)]);
        const auto c = static_cast<int32_t>(3 * f) + k;
        next_[static_cast<size_t>(c)] = head_[v];
        head_[v] = c;
      }
    }
    ref_normal_.resize(nf);
    for (size_t f = 0; f < nf; ++f) {
      const V3& a = P_[static_cast<size_t>(F_[f][0])];
      const V3& b = P_[static_cast<size_t>(F_[f][1])];
      const V3& c = P_[static_cast<size_t>(F_[f][2])];
      const V3 n = (b - a).cross(c - a);
      const double len = n.norm();
      ref_normal_[f] = len > 0.0 ? V3(n / len) : V3::Zero();
    }
    face_err_.assign(nf, 0.0);
    refused_tau2_.assign(nv, -1.0);
    crit2_.assign(nv, -1.0);
    pt_head_.assign(nf, -1);
    pt_next_.assign(nv, -1);
    pt_err_.assign(nv, 0.0);
    removed_.assign(nv, 0);
    mark_.assign(nv, 0);
    live_faces_ = static_cast<int64_t>(nf);
    eps2_ = cfg.max_error_m * cfg.max_error_m;
    cos_feature_ = std::cos(cfg.feature_angle_rad);
    cos_flip_ = std::cos(cfg.max_normal_change_rad);
  }

  DecimationResult Run() {
    DecimationResult r;
    r.input_vertices = static_cast<int64_t>(P_.size());
    r.input_faces = static_cast<int64_t>(F_.size());
    const double schedule[] = {0.125, 0.125, 0.25, 0.25, 0.5, 0.5};
    int64_t prev_removed = -1;
    for (int32_t pass = 0; pass < cfg_.max_passes; ++pass) {
      const double tau = pass < 6 ? cfg_.max_error_m * schedule[pass] : cfg_.max_error_m;
      tau2_ = tau * tau;
      int64_t removed = 0;
      for (size_t v = static_cast<size_t>(pass & 1); v < P_.size(); v += 2) {
        if (cfg_.target_faces > 0 && live_faces_ <= cfg_.target_faces) break;
        if (removed_[v] || tau2_ <= refused_tau2_[v] || crit2_[v] > tau2_) continue;
        const int ok = TryRemove(static_cast<int32_t>(v));
        removed += ok;
        if (!ok && !removed_[v]) refused_tau2_[v] = tau2_;
      }
      r.removed_vertices += removed;
      r.passes = pass + 1;
      if (cfg_.target_faces > 0 && live_faces_ <= cfg_.target_faces) break;
      // At the full threshold, stop when two consecutive passes (both parities) found little.
      const int64_t floor = static_cast<int64_t>(P_.size()) / 2000;
      if (pass >= 7 && removed <= floor && prev_removed <= floor) break;
      prev_removed = removed;
    }
    r.rejected_topology = rejected_topology_;
    r.rejected_flip = rejected_flip_;
    r.rejected_error = rejected_error_;
    for (size_t v = 0; v < P_.size(); ++v) {
      if (removed_[v]) r.max_vertex_error_m = std::max(r.max_vertex_error_m, pt_err_[v]);
    }
    // Compact faces (face_source follows) and vertices.
    const bool has_source = mesh_.face_source.size() == F_.size();
    size_t w = 0;
    for (size_t f = 0; f < F_.size(); ++f) {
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
  // Live corners of v (dead ones unlinked on the way). False when v has too many.
  bool GatherStar(int32_t v) {
    star_n_ = 0;
    int32_t* link = &head_[static_cast<size_t>(v)];
    while (*link >= 0) {
      const int32_t c = *link;
      const auto f = static_cast<size_t>(c / 3);
      if (!alive_[f] || F_[f][static_cast<size_t>(c % 3)] != v) {
        *link = next_[static_cast<size_t>(c)];
        continue;
      }
      if (star_n_ == kMaxDegree) return false;
      star_[static_cast<size_t>(star_n_++)] = c;
      link = &next_[static_cast<size_t>(c)];
    }
    return star_n_ > 0;
  }

  // Ring vertices of w into mark_ with the current stamp.
  void MarkRing(int32_t w) {
    ++stamp_;
    int32_t* link = &head_[static_cast<size_t>(w)];
    while (*link >= 0) {
      const int32_t c = *link;
      const auto f = static_cast<size_t>(c / 3);
      if (!alive_[f] || F_[f][static_cast<size_t>(c % 3)] != w) {
        *link = next_[static_cast<size_t>(c)];
        continue;
      }
      const int k = c % 3;
      mark_[static_cast<size_t>(F_[f][static_cast<size_t>((k + 1) % 3)])] = stamp_;
      mark_[static_cast<size_t>(F_[f][static_cast<size_t>((k + 2) % 3)])] = stamp_;
      link = &next_[static_cast<size_t>(c)];
    }
  }

  int TryRemove(int32_t v) {
    if (!GatherStar(v)) return RefuseUntilStarChanges(v);
    const int n = star_n_;
    const V3& pv = P_[static_cast<size_t>(v)];
    std::array<int32_t, kMaxDegree> fa{}, fb{}, succ{};
    std::array<V3, kMaxDegree> nrm;
    for (int i = 0; i < n; ++i) {
      const int32_t c = star_[static_cast<size_t>(i)];
      const Face& f = F_[static_cast<size_t>(c / 3)];
      fa[static_cast<size_t>(i)] = f[static_cast<size_t>((c % 3 + 1) % 3)];
      fb[static_cast<size_t>(i)] = f[static_cast<size_t>((c % 3 + 2) % 3)];
    }
    // Ring order: face i is followed (counter-clockwise about v) by the face whose a is i's b.
    int starts = 0, start = 0;
    for (int i = 0; i < n; ++i) {
      succ[static_cast<size_t>(i)] = -1;
      int preds = 0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        if (fa[static_cast<size_t>(j)] == fb[static_cast<size_t>(i)]) {
          if (succ[static_cast<size_t>(i)] >= 0) return RefuseUntilStarChanges(v);  // non-manifold
          succ[static_cast<size_t>(i)] = j;
        }
        if (fb[static_cast<size_t>(j)] == fa[static_cast<size_t>(i)]) ++preds;
        if (fa[static_cast<size_t>(j)] == fa[static_cast<size_t>(i)])
          return RefuseUntilStarChanges(v);
      }
      if (preds > 1) return RefuseUntilStarChanges(v);
      if (preds == 0) {
        ++starts;
        start = i;
      }
    }
    if (starts > 1) return RefuseUntilStarChanges(v);  // two fans meet at v
    const bool boundary = starts == 1;
    std::array<int, kMaxDegree> order{};
    int m = 0;
    for (int i = start; i >= 0 && m < n; i = succ[static_cast<size_t>(i)]) {
      order[static_cast<size_t>(m++)] = i;
      if (!boundary && succ[static_cast<size_t>(i)] == start) break;
    }
    if (m != n) return RefuseUntilStarChanges(v);

    // Average plane (area-weighted normals and centroids), seed §2.3 / Schroeder's criterion.
    V3 N = V3::Zero(), X = V3::Zero();
    double area = 0.0;
    for (int i = 0; i < n; ++i) {
      const V3& a = P_[static_cast<size_t>(fa[static_cast<size_t>(i)])];
      const V3& b = P_[static_cast<size_t>(fb[static_cast<size_t>(i)])];
      nrm[static_cast<size_t>(i)] = (a - pv).cross(b - pv);
      const double w = nrm[static_cast<size_t>(i)].norm();
      N += nrm[static_cast<size_t>(i)];
      X += w * (pv + a + b) / 3.0;
      area += w;
    }
    const double nlen = N.norm();
    if (!(nlen > 0.0) || !(area > 0.0)) return RefuseUntilStarChanges(v);
    X /= area;
    const double plane = N.dot(pv - X) / nlen;

    // Feature edges (dihedral angle) and boundary edges at v.
    std::array<int32_t, 4> edge_nb{};
    int edges = 0;
    if (boundary) {
      edge_nb[static_cast<size_t>(edges++)] = fa[static_cast<size_t>(order[0])];
      edge_nb[static_cast<size_t>(edges++)] =
          fb[static_cast<size_t>(order[static_cast<size_t>(n - 1)])];
    }
    if (cfg_.preserve_features) {
      for (int q = 0; q < (boundary ? n - 1 : n); ++q) {
        const auto i = static_cast<size_t>(order[static_cast<size_t>(q)]);
        const auto j = static_cast<size_t>(order[static_cast<size_t>((q + 1) % n)]);
        const double ni = nrm[i].norm(), nj = nrm[j].norm();
        if (nrm[i].dot(nrm[j]) < cos_feature_ * ni * nj) {
          if (edges == 4) return RefuseUntilStarChanges(v);  // a corner
          edge_nb[static_cast<size_t>(edges++)] = fb[i];
        }
      }
    }
    std::array<int32_t, kMaxDegree> cand{};
    int nc = 0;
    if (edges == 0) {
      if (plane * plane > tau2_) {
        crit2_[static_cast<size_t>(v)] = plane * plane;
        return 0;
      }
      for (int i = 0; i < n; ++i) cand[static_cast<size_t>(nc++)] = fa[static_cast<size_t>(i)];
    } else if (edges == 2) {
      const V3& x1 = P_[static_cast<size_t>(edge_nb[0])];
      const V3& x2 = P_[static_cast<size_t>(edge_nb[1])];
      const double crit2 = std::max(PointLineDistance2(pv, x1, x2), boundary ? plane * plane : 0.0);
      if (crit2 > tau2_) {
        crit2_[static_cast<size_t>(v)] = crit2;
        return 0;
      }
      cand[static_cast<size_t>(nc++)] = edge_nb[0];
      cand[static_cast<size_t>(nc++)] = edge_nb[1];
    } else {
      return RefuseUntilStarChanges(v);  // a corner: one, three or four feature/boundary edges
    }
    // Closest neighbour first (the paper's "slide to the closest vertex").
    std::sort(cand.begin(), cand.begin() + nc, [&](int32_t x, int32_t y) {
      return (P_[static_cast<size_t>(x)] - pv).squaredNorm() <
             (P_[static_cast<size_t>(y)] - pv).squaredNorm();
    });
    int reason = 0;  // 1 topology, 2 flip, 3 error
    bool topology = false;
    for (int ci = 0; ci < nc; ++ci) {
      const int r = TryCollapse(v, cand[static_cast<size_t>(ci)], n, fa, fb, nrm, boundary);
      if (r == 0) return 1;
      reason = std::max(reason, r);
      topology |= r == 1;
    }
    if (reason == 1) ++rejected_topology_;
    if (reason == 2) ++rejected_flip_;
    if (reason == 3) ++rejected_error_;
    // The link condition also depends on the candidates' rings, which change without v's star
    // changing: such a vertex is retried at the next threshold; flips and the error bound
    // depend on v's star alone.
    return topology ? 0 : RefuseUntilStarChanges(v);
  }

  // v fails for a reason its star alone decides (its ring's shape, a corner, every candidate's
  // flip or error test, none of which the plane threshold changes): not retried until its star
  // changes (a collapse resets crit2_ for the vertices of the faces it changes).
  int RefuseUntilStarChanges(int32_t v) {
    crit2_[static_cast<size_t>(v)] = std::numeric_limits<double>::infinity();
    return 0;
  }

  // Collapse v -> w; 0 on success, else the reason it was refused.
  int TryCollapse(int32_t v, int32_t w, int n, const std::array<int32_t, kMaxDegree>& fa,
                  const std::array<int32_t, kMaxDegree>& fb, const std::array<V3, kMaxDegree>& nrm,
                  bool boundary) {
    int shared_faces = 0;
    for (int i = 0; i < n; ++i) {
      shared_faces += (fa[static_cast<size_t>(i)] == w || fb[static_cast<size_t>(i)] == w);
    }
    if (shared_faces == 0) return 1;

    // Slid faces must neither flip nor degenerate.
    const V3& pw = P_[static_cast<size_t>(w)];
    const V3& pv = P_[static_cast<size_t>(v)];
    std::array<int, kMaxDegree> kept{};
    int nk = 0;
    for (int i = 0; i < n; ++i) {
      const int32_t a = fa[static_cast<size_t>(i)], b = fb[static_cast<size_t>(i)];
      if (a == w || b == w) continue;
      const V3& pa = P_[static_cast<size_t>(a)];
      const V3& pb = P_[static_cast<size_t>(b)];
      const V3 mnew = (pa - pw).cross(pb - pw);
      const double l2 = mnew.squaredNorm();
      const double ref = (pa - pw).squaredNorm() * (pb - pw).squaredNorm();
      if (!(l2 > 1e-20 * ref)) return 2;
      // Against the current face (no flip now) and the input face it descends from (no drift).
      const V3& mold = nrm[static_cast<size_t>(i)];
      if (mnew.dot(mold) < cos_flip_ * std::sqrt(l2 * mold.squaredNorm())) return 2;
      const V3& mref = ref_normal_[static_cast<size_t>(star_[static_cast<size_t>(i)] / 3)];
      if (mnew.dot(mref) < cos_flip_ * std::sqrt(l2)) return 2;
      kept[static_cast<size_t>(nk++)] = i;
    }
    if (nk == 0) return 2;

    // Link condition: ring(v) ∩ ring(w) = the vertices opposite edge vw (after the flip test,
    // which needs no walk over w's corners).
    MarkRing(w);
    int common = 0;
    for (int i = 0; i < n; ++i) {
      const int32_t a = fa[static_cast<size_t>(i)];
      if (a != w && mark_[static_cast<size_t>(a)] == stamp_) ++common;
    }
    // For a boundary v the last ring vertex is only a b; count it too.
    if (boundary) {
      for (int i = 0; i < n; ++i) {
        const int32_t b = fb[static_cast<size_t>(i)];
        bool is_a = false;
        for (int j = 0; j < n; ++j) is_a |= (fa[static_cast<size_t>(j)] == b);
        if (!is_a && b != w && mark_[static_cast<size_t>(b)] == stamp_) ++common;
      }
    }
    if (common != shared_faces) return 1;

    // The slid faces must stay near the surface they replace: their centroid and the midpoints
    // of their new edges against the old faces (each with its own estimate), within the bound.
    std::array<double, kMaxDegree> new_err{};
    for (int t = 0; t < nk; ++t) {
      const int i = kept[static_cast<size_t>(t)];
      const V3& pa = P_[static_cast<size_t>(fa[static_cast<size_t>(i)])];
      const V3& pb = P_[static_cast<size_t>(fb[static_cast<size_t>(i)])];
      const std::array<V3, 3> samples = {(pw + pa + pb) / 3.0, 0.5 * (pw + pa), 0.5 * (pw + pb)};
      double worst = face_err_[static_cast<size_t>(star_[static_cast<size_t>(i)] / 3)];
      for (const V3& q : samples) {
        // A face within max(bound / 2, worst) of the sample settles it: `worst` stays.
        const double enough = std::max(0.5 * cfg_.max_error_m, worst);
        double best = 1e300;
        for (int jj = 0; jj < n; ++jj) {
          const int j = (jj + i) % n;  // the face it replaces first
          const double e = face_err_[static_cast<size_t>(star_[static_cast<size_t>(j)] / 3)];
          if (e >= best) continue;
          const double d = std::sqrt(PointTriangleDistance2(
                               q, pv, P_[static_cast<size_t>(fa[static_cast<size_t>(j)])],
                               P_[static_cast<size_t>(fb[static_cast<size_t>(j)])])) +
                           e;
          best = std::min(best, d);
          if (best <= enough) break;
        }
        worst = std::max(worst, best);
      }
      if (worst > cfg_.max_error_m) return 3;
      new_err[static_cast<size_t>(i)] = worst;
    }

    // Error bound: v and every input vertex attached to v's faces must lie within max_error_m
    // of one of the slid faces.
    // Each point is tested first against the face it is attached to (when that face slides),
    // and accepted at once within max_error_m / 2.
    std::array<int, kMaxDegree> slot{};  // star index -> position in `kept`, -1 if it vanishes
    slot.fill(-1);
    for (int t = 0; t < nk; ++t) slot[static_cast<size_t>(kept[static_cast<size_t>(t)])] = t;
    pts_.clear();
    home_.clear();
    pts_.push_back(v);
    home_.push_back(0);
    for (int i = 0; i < n; ++i) {
      const auto f = static_cast<size_t>(star_[static_cast<size_t>(i)] / 3);
      const int h = std::max(0, slot[static_cast<size_t>(i)]);
      for (int32_t q = pt_head_[f]; q >= 0; q = pt_next_[static_cast<size_t>(q)]) {
        pts_.push_back(q);
        home_.push_back(h);
      }
    }
    choice_.resize(pts_.size());
    dist_.resize(pts_.size());
    for (size_t qi = 0; qi < pts_.size(); ++qi) {
      const V3& pq = P_[static_cast<size_t>(pts_[qi])];
      int best = -1;
      double best_d2 = eps2_;
      for (int tt = 0; tt < nk; ++tt) {
        const int t = (tt + home_[qi]) % nk;
        const int i = kept[static_cast<size_t>(t)];
        const double d2 =
            PointTriangleDistance2(pq, pw, P_[static_cast<size_t>(fa[static_cast<size_t>(i)])],
                                   P_[static_cast<size_t>(fb[static_cast<size_t>(i)])]);
        if (d2 <= best_d2) {
          best_d2 = d2;
          best = i;
          if (d2 <= 0.25 * eps2_) break;
        }
      }
      if (best < 0) return 3;
      choice_[qi] = best;
      dist_[qi] = std::sqrt(best_d2);
    }

    // Commit: faces with edge vw vanish, the others slide to w.
    for (int i = 0; i < n; ++i) {
      const int32_t c = star_[static_cast<size_t>(i)];
      const auto f = static_cast<size_t>(c / 3);
      pt_head_[f] = -1;
      if (fa[static_cast<size_t>(i)] == w || fb[static_cast<size_t>(i)] == w) {
        alive_[f] = 0;
        --live_faces_;
      } else {
        F_[f][static_cast<size_t>(c % 3)] = w;
        face_err_[f] = new_err[static_cast<size_t>(i)];
      }
      for (int32_t x : {fa[static_cast<size_t>(i)], fb[static_cast<size_t>(i)]}) {
        refused_tau2_[static_cast<size_t>(x)] = -1.0;
        crit2_[static_cast<size_t>(x)] = -1.0;
      }
    }
    refused_tau2_[static_cast<size_t>(w)] = -1.0;
    crit2_[static_cast<size_t>(w)] = -1.0;
    for (size_t qi = 0; qi < pts_.size(); ++qi) {
      const auto f = static_cast<size_t>(star_[static_cast<size_t>(choice_[qi])] / 3);
      const int32_t q = pts_[qi];
      pt_next_[static_cast<size_t>(q)] = pt_head_[f];
      pt_head_[f] = q;
      pt_err_[static_cast<size_t>(q)] = dist_[qi];
    }
    // v's corners join w's list.
    int32_t* link = &head_[static_cast<size_t>(v)];
    while (*link >= 0) link = &next_[static_cast<size_t>(*link)];
    *link = head_[static_cast<size_t>(w)];
    head_[static_cast<size_t>(w)] = head_[static_cast<size_t>(v)];
    head_[static_cast<size_t>(v)] = -1;
    removed_[static_cast<size_t>(v)] = 1;
    return 0;
  }

  TriangleMesh& mesh_;
  const std::vector<V3>& P_;
  std::vector<Face>& F_;
  const DecimationConfig& cfg_;
  std::vector<char> alive_, removed_;
  std::vector<int32_t> head_, next_;        // corner lists per vertex
  std::vector<int32_t> pt_head_, pt_next_;  // removed input vertices attached to faces
  std::vector<double> pt_err_;
  std::vector<V3> ref_normal_;  // unit normal of each input face (faces keep their id)
  // Per face: an estimate of its largest distance from the input surface, accumulated over the
  // slides (samples of each slid face against the faces it replaces, plus their own estimate).
  std::vector<double> face_err_;
  // Per vertex: the squared threshold at which it was last refused; it is not retried until the
  // threshold rises or its star changes (then -1).
  std::vector<double> refused_tau2_;
  // Per vertex: the squared plane (or line) distance that last failed the threshold, while its
  // star is unchanged (-1 otherwise): skipped without looking at the star until tau exceeds it.
  // +infinity (RefuseUntilStarChanges): refused for a reason no threshold changes.
  std::vector<double> crit2_;
  std::vector<int32_t> mark_;
  int32_t stamp_ = 0;
  std::array<int32_t, kMaxDegree> star_{};
  int star_n_ = 0;
  std::vector<int32_t> pts_;
  std::vector<int> choice_, home_;
  std::vector<double> dist_;
  int64_t live_faces_ = 0;
  double eps2_ = 0.0, tau2_ = 0.0, cos_feature_ = 0.0, cos_flip_ = 0.0;
  int64_t rejected_topology_ = 0, rejected_flip_ = 0, rejected_error_ = 0;
};

}  // namespace

Status DecimationConfig::Validate() const {
  if (!(max_error_m > 0.0) || !std::isfinite(max_error_m)) {
    return InvalidArgument("decimation: max_error_m must be > 0, got " +
                           std::to_string(max_error_m));
  }
  if (!(feature_angle_rad > 0.0 && feature_angle_rad <= kPi)) {
    return InvalidArgument("decimation: feature_angle_rad must be in (0, pi], got " +
                           std::to_string(feature_angle_rad));
  }
  if (!(max_normal_change_rad > 0.0 && max_normal_change_rad < 0.5 * kPi)) {
    return InvalidArgument("decimation: max_normal_change_rad must be in (0, pi/2), got " +
                           std::to_string(max_normal_change_rad));
  }
  if (max_passes < 1) {
    return InvalidArgument("decimation: max_passes must be >= 1, got " +
                           std::to_string(max_passes));
  }
  if (!(boundary_weight > 0.0) || !std::isfinite(boundary_weight)) {
    return InvalidArgument("decimation: boundary_weight must be > 0, got " +
                           std::to_string(boundary_weight));
  }
  if (target_faces < 0) {
    return InvalidArgument("decimation: target_faces must be >= 0, got " +
                           std::to_string(target_faces));
  }
  return Status::Ok();
}

Result<DecimationResult> Decimate(TriangleMesh& mesh, const DecimationConfig& config) {
  TM_RETURN_IF_ERROR(config.Validate());
  TM_RETURN_IF_ERROR(mesh.Validate());
  if (mesh.vertices.size() > static_cast<size_t>(INT32_MAX / 4)) {
    return InvalidArgument("decimation: too many vertices (" +
                           std::to_string(mesh.vertices.size()) + ")");
  }
  Decimator d(mesh, config);
  return d.Run();
}

Result<DecimationResult> Decimate(TriangleMesh& mesh, const DecimationConfig& config,
                                  DecimationMethod method) {
  return method == DecimationMethod::kQuadric ? DecimateQuadric(mesh, config)
                                              : Decimate(mesh, config);
}

std::string_view DecimationMethodName(DecimationMethod method) {
  return method == DecimationMethod::kQuadric ? "quadric" : "schroeder";
}

Result<DecimationMethod> ParseDecimationMethod(std::string_view name) {
  if (name == "schroeder") return DecimationMethod::kSchroeder;
  if (name == "quadric") return DecimationMethod::kQuadric;
  return InvalidArgument("decimation: method must be schroeder or quadric, got '" +
                         std::string(name) + "'");
}

}  // namespace terramesh::terrain
