// A uniform grid over the plan-view (x, y) bounding boxes of a mesh's faces: the spatial index for
// footprint queries and the fallback of point location. Each face is listed in every cell its box
// overlaps (CSR layout). docs/planning.md §Point location.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/core/triangle_mesh.hpp"

namespace terramesh::planning {

class FaceGrid {
 public:
  // Cell size defaults to about two faces per cell: 1.5 * sqrt(plan area / faces).
  explicit FaceGrid(const TriangleMesh& mesh, double cell_m = 0.0);

  // Calls fn(face) once for every face whose box overlaps [x0, x1] x [y0, y1].
  template <class Fn>
  void ForEachInBox(double x0, double y0, double x1, double y1, Fn&& fn) const {
    if (cells_x_ == 0 || x1 < min_x_ || y1 < min_y_ || x0 > max_x_ || y0 > max_y_) return;
    const int32_t i0 = CellX(x0), i1 = CellX(x1), j0 = CellY(y0), j1 = CellY(y1);
    for (int32_t j = j0; j <= j1; ++j) {
      for (int32_t i = i0; i <= i1; ++i) {
        const size_t c =
            static_cast<size_t>(j) * static_cast<size_t>(cells_x_) + static_cast<size_t>(i);
        for (uint32_t s = begin_[c]; s < begin_[c + 1]; ++s) {
          const int32_t f = ids_[s];
          const auto& b = box_[static_cast<size_t>(f)];
          if (b[0] > x1 || b[2] < x0 || b[1] > y1 || b[3] < y0) continue;
          // Report a face only from the cell holding the low corner of box ∩ query: once.
          if (CellX(std::max(x0, b[0])) != i || CellY(std::max(y0, b[1])) != j) {
            continue;
          }
          fn(f);
        }
      }
    }
  }

  double cell_m() const { return cell_m_; }
  size_t MemoryBytes() const {
    return begin_.capacity() * sizeof(uint32_t) + ids_.capacity() * sizeof(int32_t) +
           box_.capacity() * sizeof(box_[0]);
  }

 private:
  int32_t CellX(double x) const {
    return std::clamp(static_cast<int32_t>(std::floor((x - min_x_) / cell_m_)), 0, cells_x_ - 1);
  }
  int32_t CellY(double y) const {
    return std::clamp(static_cast<int32_t>(std::floor((y - min_y_) / cell_m_)), 0, cells_y_ - 1);
  }

  double min_x_ = 0.0, min_y_ = 0.0, max_x_ = 0.0, max_y_ = 0.0;
  double cell_m_ = 1.0;
  int32_t cells_x_ = 0, cells_y_ = 0;
  std::vector<uint32_t> begin_;             // cells + 1
  std::vector<int32_t> ids_;                // face ids per cell
  std::vector<std::array<double, 4>> box_;  // per face: min x, min y, max x, max y
};

}  // namespace terramesh::planning

namespace terramesh::planning {

// Sums of the powers of points up to the second: least-squares planes and RMS residuals of any
// union of point sets, each summed once (relative to a reference point, shifted on merging).
struct Moments {
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0, szz = 0;
  void Add(double x, double y, double z) {
    n += 1, sx += x, sy += y, sz += z;
    sxx += x * x, sxy += x * y, syy += y * y, sxz += x * z, syz += y * z, szz += z * z;
  }
  // Adds m's points moved by (X, Y, Z).
  void AddShifted(const Moments& m, double X, double Y, double Z) {
    n += m.n, sx += m.sx + m.n * X, sy += m.sy + m.n * Y, sz += m.sz + m.n * Z;
    sxx += m.sxx + 2 * X * m.sx + m.n * X * X;
    syy += m.syy + 2 * Y * m.sy + m.n * Y * Y;
    szz += m.szz + 2 * Z * m.sz + m.n * Z * Z;
    sxy += m.sxy + X * m.sy + Y * m.sx + m.n * X * Y;
    sxz += m.sxz + X * m.sz + Z * m.sx + m.n * X * Z;
    syz += m.syz + Y * m.sz + Z * m.sy + m.n * Y * Z;
  }
};

// A run of points in structure-of-arrays form (FootprintGrid::ForEachInDisc).
struct FootprintRun {
  const double* x;
  const double* y;
  const double* z;
  size_t n;
};

// The footprint's point index: the mesh vertices in a uniform plan-view grid (CSR layout); a cell
// holding at least dense_min points also keeps their moments (about the cell centre and its
// lowest z) and their z range, so a footprint over a dense scan can take a whole cell at once.
class FootprintGrid {
 public:
  struct DenseCell {
    double cx = 0, cy = 0;  // cell centre
    double zmin = 0, zmax = 0;
    Moments moments;              // of (x - cx, y - cy, z - zmin)
    uint32_t begin = 0, end = 0;  // its points in the SoA arrays of ForEachInDisc
  };

  FootprintGrid(const std::vector<Eigen::Vector3d>& points, double cell_m, int32_t dense_min = 8);

  // For every cell overlapping [x0, x1] x [y0, y1]: dense(cell) for a dense cell (returning
  // false asks for its points instead), and point(index) for each point of the other cells.
  template <class PointFn, class DenseFn>
  void ForEach(double x0, double y0, double x1, double y1, PointFn&& point, DenseFn&& dense) const {
    if (cells_x_ == 0 || x1 < min_x_ || y1 < min_y_ || x0 > max_x_ || y0 > max_y_) return;
    const int32_t i0 = CellX(x0), i1 = CellX(x1), j0 = CellY(y0), j1 = CellY(y1);
    for (int32_t j = j0; j <= j1; ++j) {
      for (int32_t i = i0; i <= i1; ++i) {
        const size_t c =
            static_cast<size_t>(j) * static_cast<size_t>(cells_x_) + static_cast<size_t>(i);
        const int32_t d = dense_of_[c];
        if (d >= 0 && dense(dense_[static_cast<size_t>(d)])) continue;
        for (uint32_t s = begin_[c]; s < begin_[c + 1]; ++s) point(ids_[s]);
      }
    }
  }
  // The cells that can hold a point of the disc of radius r around (cx, cy), visited in the order
  // of ForEach (rows up, cells left to right, points by index), the points handed over in runs:
  // run(begin, end) over copies of the points stored cell by cell, so the cells of a row with no
  // dense cell come as one contiguous run. Every cell holding a point within r is visited (with a
  // margin), and a few beyond, so a caller that keeps the points, and the dense cells by their
  // centre, within r sees what ForEach over the disc's box gives it, in the same order.
  template <class RunFn, class DenseFn>
  void ForEachRunInDisc(double cx, double cy, double r, RunFn&& run, DenseFn&& dense) const {
    if (cells_x_ == 0 || cx + r < min_x_ || cy + r < min_y_ || cx - r > max_x_ || cy - r > max_y_) {
      return;
    }
    // The ranges are widened by eps, far more than the rounding of any cell index (a point's
    // cell is floor((x - min) / cell); a range end here is trunc((x -+ eps - min) * (1 / cell))),
    // so they hold every cell a point within r can be filed in, and perhaps one more.
    const double eps = 1e-6 + 1e-12 * (std::abs(cx) + std::abs(cy));
    const double re = r + eps, re2 = re * re;
    const int32_t j0 = RangeY(cy - re), j1 = RangeY(cy + re);
    const size_t nx = static_cast<size_t>(cells_x_);
    // First every row's cell range (independent square roots, pipelined), then the runs.
    constexpr int32_t kMaxRows = 64;
    std::array<size_t, 2 * kMaxRows> range;
    int32_t rows = 0;
    for (int32_t j = j0; j <= j1; ++j) {
      const double lo = min_y_ + static_cast<double>(j) * cell_m_ - eps;
      const double hi = lo + cell_m_ + 2.0 * eps;
      const double dy = std::max({0.0, lo - cy, cy - hi});
      const double w = std::sqrt(std::max(0.0, re2 - dy * dy)) + eps;
      const size_t row = static_cast<size_t>(j) * nx;
      range[static_cast<size_t>(2 * rows)] = row + static_cast<size_t>(RangeX(cx - w));
      range[static_cast<size_t>(2 * rows + 1)] = row + static_cast<size_t>(RangeX(cx + w));
      if (++rows == kMaxRows || j == j1) {
        for (int32_t q = 0; q < rows; ++q) {
          const size_t ca = range[static_cast<size_t>(2 * q)];
          const size_t cb = range[static_cast<size_t>(2 * q + 1)];
          if (cell_[cb + 1].dense_before == cell_[ca].dense_before) {
            run(sorted_.data() + cell_[ca].begin, sorted_.data() + cell_[cb + 1].begin);
            continue;
          }
          for (size_t c = ca; c <= cb; ++c) {
            const int32_t d = dense_of_[c];
            if (d >= 0 && dense(dense_[static_cast<size_t>(d)])) continue;
            run(sorted_.data() + cell_[c].begin, sorted_.data() + cell_[c + 1].begin);
          }
        }
        rows = 0;
      }
    }
  }

  // The disc query of the footprints, over a second layout: the points of the cells that are not
  // dense, filed in a coarser grid of their own (sparse_cell_m(), a whole number of cells, for
  // about 2.5 points a cell: fewer rows to visit), and the dense cells filed by the coarse cell
  // they lie in. For each coarse row of the disc's chord (widened as in ForEachRunInDisc, so a
  // few cells beyond come too; the caller filters): points(x, y, z, n), a structure-of-arrays
  // run of its non-dense points (readable three entries past the end), and dense(begin, end),
  // the range of its dense cells in dense_soa() / coarse_dense(). Every point within r and every
  // dense cell holding one is handed over, as by ForEachRunInDisc.
  template <class PointsFn, class DenseFn>
  void ForEachInDisc(double cx, double cy, double r, PointsFn&& points, DenseFn&& dense) const {
    if (cells_x_ == 0 || cx + r < min_x_ || cy + r < min_y_ || cx - r > max_x_ || cy - r > max_y_) {
      return;
    }
    const double eps = 1e-6 + 1e-12 * (std::abs(cx) + std::abs(cy));
    const double re = r + eps, re2 = re * re;
    const int32_t j0 = Index(cy - re, min_y_, sp_inv_m_, sp_y_);
    const int32_t j1 = Index(cy + re, min_y_, sp_inv_m_, sp_y_);
    for (int32_t j = j0; j <= j1; ++j) {
      const double lo = min_y_ + static_cast<double>(j) * sp_cell_m_ - eps;
      const double hi = lo + sp_cell_m_ + 2.0 * eps;
      const double dy = std::max({0.0, lo - cy, cy - hi});
      const double w = std::sqrt(std::max(0.0, re2 - dy * dy)) + eps;
      const size_t row = static_cast<size_t>(j) * static_cast<size_t>(sp_x_);
      const SparseCell& a =
          sp_cell_[row + static_cast<size_t>(Index(cx - w, min_x_, sp_inv_m_, sp_x_))];
      const SparseCell& b =
          sp_cell_[row + static_cast<size_t>(Index(cx + w, min_x_, sp_inv_m_, sp_x_)) + 1];
      if (b.points > a.points) {
        points(px_.data() + a.points, py_.data() + a.points, pz_.data() + a.points,
               static_cast<size_t>(b.points - a.points));
      }
      if (b.dense > a.dense) dense(a.dense, b.dense);
    }
  }
  // Starts loading the cell records ForEachInDisc(cx, cy, r, ...) will read (a search calls it for
  // the faces it is about to cost, so that their cache misses overlap).
  void PrefetchDisc(double cx, double cy, double r) const {
    if (cells_x_ == 0) return;
    const int32_t j0 = Index(cy - r, min_y_, sp_inv_m_, sp_y_);
    const int32_t j1 = Index(cy + r, min_y_, sp_inv_m_, sp_y_);
    const int32_t i0 = Index(cx - r, min_x_, sp_inv_m_, sp_x_);
    const int32_t i1 = Index(cx + r, min_x_, sp_inv_m_, sp_x_);
    for (int32_t j = j0; j <= j1; ++j) {
      const size_t row = static_cast<size_t>(j) * static_cast<size_t>(sp_x_);
      __builtin_prefetch(&sp_cell_[row + static_cast<size_t>(i0)]);
      __builtin_prefetch(&sp_cell_[row + static_cast<size_t>(i1) + 1]);
    }
  }
  // The dense cells in ForEachInDisc's order, structure of arrays (each readable three entries
  // past the end): centre, z range, and the moments of the cell's points about dense_origin().
  struct DenseArrays {
    const double* cx;
    const double* cy;
    const double* zmin;
    const double* zmax;
    const double* m[10];  // n, sx, sy, sz, sxx, sxy, syy, sxz, syz, szz
  };
  const DenseArrays& dense_soa() const { return dense_soa_; }
  const Eigen::Vector3d& dense_origin() const { return dense_origin_; }
  const DenseCell& coarse_dense(uint32_t d) const { return sp_dense_[d]; }
  // A dense cell's points (its DenseCell::begin, end) in the arrays of ForEachInDisc.
  FootprintRun DensePoints(const DenseCell& d) const {
    return {px_.data() + d.begin, py_.data() + d.begin, pz_.data() + d.begin,
            static_cast<size_t>(d.end - d.begin)};
  }

  double cell_m() const { return cell_m_; }
  double sparse_cell_m() const { return sp_cell_m_; }
  size_t dense_cell_count() const { return dense_.size(); }
  size_t MemoryBytes() const {
    return begin_.capacity() * sizeof(uint32_t) + ids_.capacity() * sizeof(int32_t) +
           dense_of_.capacity() * sizeof(int32_t) + dense_.capacity() * sizeof(DenseCell) +
           cell_.capacity() * sizeof(CellStart) + sorted_.capacity() * sizeof(sorted_[0]) +
           sp_cell_.capacity() * sizeof(SparseCell) + sp_dense_.capacity() * sizeof(DenseCell) +
           (px_.capacity() + py_.capacity() + pz_.capacity() + dense_values_.capacity()) *
               sizeof(double);
  }

 private:
  int32_t CellX(double x) const {
    return std::clamp(static_cast<int32_t>(std::floor((x - min_x_) / cell_m_)), 0, cells_x_ - 1);
  }
  int32_t CellY(double y) const {
    return std::clamp(static_cast<int32_t>(std::floor((y - min_y_) / cell_m_)), 0, cells_y_ - 1);
  }
  // Cell ranges of ForEachRunInDisc: truncation of a multiplication, no floor, no division.
  int32_t RangeX(double x) const {
    const double t = (x - min_x_) * inv_cell_m_;
    return t <= 0.0                                 ? 0
           : t >= static_cast<double>(cells_x_ - 1) ? cells_x_ - 1
                                                    : static_cast<int32_t>(t);
  }
  int32_t RangeY(double y) const {
    const double t = (y - min_y_) * inv_cell_m_;
    return t <= 0.0                                 ? 0
           : t >= static_cast<double>(cells_y_ - 1) ? cells_y_ - 1
                                                    : static_cast<int32_t>(t);
  }
  // The cell of x in a grid of n cells from lo at 1 / inv_m cells a metre, clamped: truncation
  // of a multiplication, monotone in x (the points are filed with it too).
  static int32_t Index(double x, double lo, double inv_m, int32_t n) {
    const double t = (x - lo) * inv_m;
    return t <= 0.0 ? 0 : t >= static_cast<double>(n - 1) ? n - 1 : static_cast<int32_t>(t);
  }
  double min_x_ = 0.0, min_y_ = 0.0, max_x_ = 0.0, max_y_ = 0.0;
  double cell_m_ = 1.0, inv_cell_m_ = 1.0;
  // ForEachInDisc's layout: a grid of sp_x_ x sp_y_ cells of sp_cell_m_ (a whole number of cells,
  // from the same corner, so each cell lies in one of them), listing (CSR) the points of its
  // non-dense cells and its dense cells (sp_dense_, copies of dense_ in this order). The points:
  // the non-dense ones in this order, then each dense cell's (DenseCell::begin, end); x, y, z in
  // separate arrays.
  struct SparseCell {
    uint32_t points;  // first point
    uint32_t dense;   // first dense cell
  };
  double sp_cell_m_ = 1.0, sp_inv_m_ = 1.0;
  int32_t sp_x_ = 0, sp_y_ = 0;
  std::vector<SparseCell> sp_cell_;  // sp_x_ * sp_y_ + 1
  std::vector<DenseCell> sp_dense_;
  std::vector<double> px_, py_, pz_;
  std::vector<double> dense_values_;  // 14 arrays of sp_dense_.size() + 3
  DenseArrays dense_soa_{};
  Eigen::Vector3d dense_origin_ = Eigen::Vector3d::Zero();
  int32_t cells_x_ = 0, cells_y_ = 0;
  std::vector<uint32_t> begin_;  // cells + 1
  std::vector<int32_t> ids_;
  std::vector<int32_t> dense_of_;  // per cell: index into dense_, or -1
  std::vector<DenseCell> dense_;
  struct CellStart {
    uint32_t begin;         // begin_[c]
    uint32_t dense_before;  // dense cells before cell c
  };
  std::vector<CellStart> cell_;          // cells + 1
  std::vector<Eigen::Vector3d> sorted_;  // the points in ids_ order
};

}  // namespace terramesh::planning
