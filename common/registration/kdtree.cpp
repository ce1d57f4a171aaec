#include "common/registration/kdtree.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <nanoflann.hpp>
// Forest::Build permutes the points into the tree's leaf order through KDTreeBaseClass::vAcc,
// public in nanoflann 1.4 (Debian 12; renamed vAcc_ in 1.5).
static_assert(NANOFLANN_VERSION >= 0x140 && NANOFLANN_VERSION < 0x150,
              "kdtree.cpp relies on nanoflann 1.4's KDTreeBaseClass::vAcc");

#include "common/registration/parallel.hpp"

namespace terramesh::registration {
namespace {

// Row-major N x D coordinates, the dataset adaptor nanoflann expects.
template <int D>
struct Coordinates {
  std::vector<double> data;
  size_t kdtree_get_point_count() const { return data.size() / D; }
  double kdtree_get_pt(size_t idx, size_t dim) const { return data[idx * D + dim]; }
  template <class Bbox>
  bool kdtree_get_bbox(Bbox& /*bb*/) const {
    return false;
  }
};

template <int D>
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Coordinates<D>>,
                                        Coordinates<D>, D, uint32_t>;

constexpr size_t kLeafSize = 10;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A 1-NN result set that starts from a known candidate: nanoflann prunes every branch farther
// than the best distance so far, so a close start prunes from the first node on.
struct BoundedNearest {
  double best;
  uint32_t index;
  bool full() const { return true; }
  double worstDist() const { return best; }
  bool addPoint(double dist, uint32_t i) {
    if (dist < best) {
      best = dist;
      index = i;
    }
    return true;
  }
};

template <int D>
double RowDistance2(const double* q, const std::vector<double>& data, size_t row) {
  const double* r = &data[row * D];
  double s = 0.0;
  for (int d = 0; d < D; ++d) {
    const double diff = q[d] - r[d];
    s += diff * diff;
  }
  return s;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

double WeightedDistance2(const MetricWeights& w, const Eigen::Vector3d& p_a,
                         const Eigen::Vector3d& n_a, double k_a, const Eigen::Vector3d& p_b,
                         const Eigen::Vector3d& n_b, double k_b) {
  const double dk = k_a - k_b;
  return (p_a - p_b).squaredNorm() + w.normal_weight_m2 * (n_a - n_b).squaredNorm() +
         w.curvature_weight_m2 * dk * dk;
}

// ---------------------------------------------------------------- FeatureTree

// The scaled coordinates, and nanoflann trees over two halves of them split at the median of
// the widest coordinate (one tree below kSplitMin points). A query searches its own half first,
// then the other only if the splitting plane is nearer than the best match so far: the exact
// nearest neighbour of the whole set. The halves are built in parallel; the split does not
// depend on the thread count, so neither do the results.
template <int D>
class Forest {
 public:
  static constexpr size_t kSplitMin = 4096;

  void Build(std::vector<double> coords, int threads) {
    all_ = std::move(coords);
    const size_t n = all_.size() / D;
    parts_.clear();
    if (n < kSplitMin) {
      parts_.resize(1);
      parts_[0].c.data = all_;
      parts_[0].global.resize(n);
      for (size_t i = 0; i < n; ++i) parts_[0].global[i] = static_cast<uint32_t>(i);
    } else {
      std::array<double, D> lo, hi;
      lo.fill(kInfinity);
      hi.fill(-kInfinity);
      for (size_t i = 0; i < n; ++i) {
        for (int d = 0; d < D; ++d) {
          lo[d] = std::min(lo[d], all_[i * D + d]);
          hi[d] = std::max(hi[d], all_[i * D + d]);
        }
      }
      split_dim_ = 0;
      for (int d = 1; d < D; ++d) {
        if (hi[d] - lo[d] > hi[split_dim_] - lo[split_dim_]) split_dim_ = d;
      }
      std::vector<double> v(n);
      for (size_t i = 0; i < n; ++i) v[i] = all_[i * D + split_dim_];
      auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
      std::nth_element(v.begin(), mid, v.end());
      split_ = *mid;
      parts_.resize(2);
      for (size_t i = 0; i < n; ++i) {
        Part& p = parts_[all_[i * D + split_dim_] < split_ ? 0 : 1];
        p.global.push_back(static_cast<uint32_t>(i));
        p.c.data.insert(p.c.data.end(), all_.begin() + static_cast<std::ptrdiff_t>(i * D),
                        all_.begin() + static_cast<std::ptrdiff_t>((i + 1) * D));
      }
    }
    const int used = std::min<int>(threads, static_cast<int>(parts_.size()));
    ParallelFor(parts_.size(), used, [&](size_t k) {
      Part& p = parts_[k];
      p.tree =
          std::make_unique<Tree<D>>(D, p.c, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
      // Store the points in the tree's leaf order, so that a leaf is read from contiguous memory:
      // nanoflann reads point vAcc[i] for leaf slot i; after the permutation slot i holds it.
      std::vector<uint32_t>& slots = p.tree->vAcc;
      std::vector<double> data(p.c.data.size());
      std::vector<uint32_t> global(slots.size());
      for (size_t i = 0; i < slots.size(); ++i) {
        std::copy_n(p.c.data.begin() + static_cast<std::ptrdiff_t>(size_t{slots[i]} * D), D,
                    data.begin() + static_cast<std::ptrdiff_t>(i * D));
        global[i] = p.global[slots[i]];
        slots[i] = static_cast<uint32_t>(i);
      }
      p.c.data = std::move(data);
      p.global = std::move(global);
    });
  }

  // The nearest within max_distance2 (+infinity beyond), from the hint (a global index, or -1).
  Neighbor Nearest(const double* q, int32_t hint, double max_distance2) const {
    // Points at exactly max_distance2 must be found: start just above it (1 + 2⁻⁵⁰: more than
    // one ulp, less than any distance the callers tell apart).
    double best = max_distance2 * (1.0 + 0x1p-50) + std::numeric_limits<double>::min();
    const bool hinted = hint >= 0 && static_cast<size_t>(hint) < size();
    int32_t best_index = hinted ? hint : -1;
    if (hinted) best = std::min(best, RowDistance2<D>(q, all_, static_cast<size_t>(hint)));
    const nanoflann::SearchParams params(32, 0.0f, false);
    auto search = [&](const Part& p) {
      BoundedNearest r{best, std::numeric_limits<uint32_t>::max()};
      p.tree->findNeighbors(r, q, params);
      if (r.index != std::numeric_limits<uint32_t>::max()) {
        best = r.best;
        best_index = static_cast<int32_t>(p.global[r.index]);
      }
    };
    if (parts_.size() == 1) {
      search(parts_[0]);
    } else {
      const double off = q[split_dim_] - split_;
      const size_t own = off < 0.0 ? 0 : 1;
      search(parts_[own]);
      // Every point of the other half is at least |off| away along the split coordinate.
      if (off * off < best) search(parts_[1 - own]);
    }
    if (!(best <= max_distance2)) return {hinted ? hint : -1, kInfinity};
    return {best_index, best};
  }

  size_t size() const { return all_.size() / D; }

 private:
  struct Part {
    Coordinates<D> c;
    std::vector<uint32_t> global;  // local index -> index in the cloud
    std::unique_ptr<Tree<D>> tree;
  };
  std::vector<double> all_;  // row-major, cloud order
  std::vector<Part> parts_;
  int split_dim_ = 0;
  double split_ = 0.0;
};

class FeatureTree::Impl {
 public:
  MetricWeights weights;
  double sn = 0.0;  // √α4..6
  double sk = 0.0;  // √α7
  std::unique_ptr<Forest<3>> f3;
  std::unique_ptr<Forest<7>> f7;
};

FeatureTree::FeatureTree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FeatureTree::FeatureTree(FeatureTree&&) noexcept = default;
FeatureTree& FeatureTree::operator=(FeatureTree&&) noexcept = default;
FeatureTree::~FeatureTree() = default;

Result<FeatureTree> FeatureTree::Build(const FeatureCloud& cloud, const MetricWeights& weights,
                                       int threads) {
  if (cloud.empty()) return InvalidArgument("FeatureTree: empty cloud");
  if (!(weights.normal_weight_m2 >= 0.0) || !(weights.curvature_weight_m2 >= 0.0) ||
      !std::isfinite(weights.normal_weight_m2) || !std::isfinite(weights.curvature_weight_m2)) {
    return InvalidArgument("FeatureTree: weights must be finite and >= 0 (normal_weight_m2=" +
                           std::to_string(weights.normal_weight_m2) + ", curvature_weight_m2=" +
                           std::to_string(weights.curvature_weight_m2) + ")");
  }
  const bool is3 = weights.is_3d();
  if (!is3 && (cloud.normals.size() != cloud.size() || cloud.curvature.size() != cloud.size())) {
    return InvalidArgument("FeatureTree: 7-D search needs one normal and one curvature per point");
  }
  auto impl = std::make_unique<Impl>();
  impl->weights = weights;
  impl->sn = std::sqrt(weights.normal_weight_m2);
  impl->sk = std::sqrt(weights.curvature_weight_m2);
  const size_t n = cloud.size();
  if (n > std::numeric_limits<uint32_t>::max() / 2) {
    return InvalidArgument("FeatureTree: too many points: " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!Finite(cloud.points[i]) ||
        (!is3 && (!Finite(cloud.normals[i]) || !std::isfinite(cloud.curvature[i])))) {
      return InvalidArgument("FeatureTree: non-finite value at point " + std::to_string(i));
    }
  }
  if (is3) {
    std::vector<double> c(n * 3);
    for (size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) c[i * 3 + static_cast<size_t>(d)] = cloud.points[i][d];
    }
    impl->f3 = std::make_unique<Forest<3>>();
    impl->f3->Build(std::move(c), threads);
  } else {
    std::vector<double> c(n * 7);
    for (size_t i = 0; i < n; ++i) {
      double* row = &c[i * 7];
      for (int d = 0; d < 3; ++d) {
        row[d] = cloud.points[i][d];
        row[3 + d] = impl->sn * cloud.normals[i][d];
      }
      row[6] = impl->sk * cloud.curvature[i];
    }
    impl->f7 = std::make_unique<Forest<7>>();
    impl->f7->Build(std::move(c), threads);
  }
  return FeatureTree(std::move(impl));
}

Neighbor FeatureTree::Nearest(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                              double curvature) const {
  return Nearest(point, normal, curvature, -1, kInfinity);
}

Neighbor FeatureTree::Nearest(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                              double curvature, int32_t hint, double max_distance2) const {
  if (impl_->f3) {
    const double q[3] = {point.x(), point.y(), point.z()};
    return impl_->f3->Nearest(q, hint, max_distance2);
  }
  const double q[7] = {point.x(),
                       point.y(),
                       point.z(),
                       impl_->sn * normal.x(),
                       impl_->sn * normal.y(),
                       impl_->sn * normal.z(),
                       impl_->sk * curvature};
  return impl_->f7->Nearest(q, hint, max_distance2);
}

size_t FeatureTree::size() const { return impl_->f3 ? impl_->f3->size() : impl_->f7->size(); }
int FeatureTree::dimension() const { return impl_->f3 ? 3 : 7; }
const MetricWeights& FeatureTree::weights() const { return impl_->weights; }

Neighbor BruteForceNearest(const FeatureCloud& cloud, const MetricWeights& weights,
                           const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                           double curvature) {
  TM_CHECK(!cloud.empty());
  const bool is3 = weights.is_3d();
  Neighbor best{-1, std::numeric_limits<double>::infinity()};
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double d2 = is3 ? (cloud.points[i] - point).squaredNorm()
                          : WeightedDistance2(weights, cloud.points[i], cloud.normals[i],
                                              cloud.curvature[i], point, normal, curvature);
    if (d2 < best.distance2) best = {static_cast<int32_t>(i), d2};
  }
  return best;
}

// ---------------------------------------------------------------- PointTree

class PointTree::Impl {
 public:
  Coordinates<3> c;
  std::unique_ptr<Tree<3>> tree;
};

PointTree::PointTree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PointTree::PointTree(PointTree&&) noexcept = default;
PointTree& PointTree::operator=(PointTree&&) noexcept = default;
PointTree::~PointTree() = default;

Result<PointTree> PointTree::Build(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return InvalidArgument("PointTree: empty point set");
  auto impl = std::make_unique<Impl>();
  impl->c.data.resize(points.size() * 3);
  for (size_t i = 0; i < points.size(); ++i) {
    if (!Finite(points[i])) {
      return InvalidArgument("PointTree: non-finite point " + std::to_string(i));
    }
    for (int d = 0; d < 3; ++d) impl->c.data[i * 3 + static_cast<size_t>(d)] = points[i][d];
  }
  impl->tree =
      std::make_unique<Tree<3>>(3, impl->c, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  return PointTree(std::move(impl));
}

void PointTree::Knn(const Eigen::Vector3d& query, size_t k, std::vector<Neighbor>& out) const {
  out.clear();
  k = std::min(k, size());
  if (k == 0) return;
  std::vector<uint32_t> idx(k);
  std::vector<double> d2(k);
  const double q[3] = {query.x(), query.y(), query.z()};
  const size_t found = impl_->tree->knnSearch(q, k, idx.data(), d2.data());
  out.reserve(found);
  for (size_t i = 0; i < found; ++i) out.push_back({static_cast<int32_t>(idx[i]), d2[i]});
}

void PointTree::Radius(const Eigen::Vector3d& query, double radius_m,
                       std::vector<Neighbor>& out) const {
  out.clear();
  std::vector<std::pair<uint32_t, double>> hits;
  const double q[3] = {query.x(), query.y(), query.z()};
  nanoflann::SearchParams params;
  params.sorted = true;
  impl_->tree->radiusSearch(q, radius_m * radius_m, hits, params);
  out.reserve(hits.size());
  for (const auto& [i, d2] : hits) out.push_back({static_cast<int32_t>(i), d2});
}

Neighbor PointTree::Nearest(const Eigen::Vector3d& query) const {
  uint32_t index = 0;
  double d2 = 0.0;
  const double q[3] = {query.x(), query.y(), query.z()};
  impl_->tree->knnSearch(q, 1, &index, &d2);
  return {static_cast<int32_t>(index), d2};
}

size_t PointTree::size() const { return impl_->c.kdtree_get_point_count(); }

}  // namespace terramesh::registration
