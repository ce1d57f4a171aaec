#include "common/planning/face_grid.hpp"

#include <algorithm>
#include <limits>

namespace terramesh::planning {

FaceGrid::FaceGrid(const TriangleMesh& mesh, double cell_m) {
  const size_t n = mesh.faces.size();
  box_.resize(n);
  min_x_ = min_y_ = std::numeric_limits<double>::infinity();
  max_x_ = max_y_ = -std::numeric_limits<double>::infinity();
  for (size_t f = 0; f < n; ++f) {
    const Face& t = mesh.faces[f];
    const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<size_t>(t[2])];
    box_[f] = {std::min({a.x(), b.x(), c.x()}), std::min({a.y(), b.y(), c.y()}),
               std::max({a.x(), b.x(), c.x()}), std::max({a.y(), b.y(), c.y()})};
    min_x_ = std::min(min_x_, box_[f][0]);
    min_y_ = std::min(min_y_, box_[f][1]);
    max_x_ = std::max(max_x_, box_[f][2]);
    max_y_ = std::max(max_y_, box_[f][3]);
  }
  if (n == 0) return;
  const double w = std::max(max_x_ - min_x_, 1e-9), h = std::max(max_y_ - min_y_, 1e-9);
  cell_m_ = cell_m > 0.0 ? cell_m : 1.5 * std::sqrt(w * h / static_cast<double>(n));
  // Keep the cell count bounded (about 4 cells per face at most) for very elongated meshes.
  const double max_cells = 4.0 * static_cast<double>(n) + 16.0;
  while ((w / cell_m_ + 1.0) * (h / cell_m_ + 1.0) > max_cells) cell_m_ *= 1.5;
  cells_x_ = static_cast<int32_t>(std::floor(w / cell_m_)) + 1;
  cells_y_ = static_cast<int32_t>(std::floor(h / cell_m_)) + 1;
  const size_t cells = static_cast<size_t>(cells_x_) * static_cast<size_t>(cells_y_);
  begin_.assign(cells + 1, 0);
  for (size_t f = 0; f < n; ++f) {
    const auto& b = box_[f];
    for (int32_t j = CellY(b[1]); j <= CellY(b[3]); ++j) {
      for (int32_t i = CellX(b[0]); i <= CellX(b[2]); ++i) {
        ++begin_[static_cast<size_t>(j) * static_cast<size_t>(cells_x_) + static_cast<size_t>(i) +
                 1];
      }
    }
  }
  for (size_t c = 0; c < cells; ++c) begin_[c + 1] += begin_[c];
  ids_.resize(begin_[cells]);
  std::vector<uint32_t> fill(begin_.begin(), begin_.end() - 1);
  for (size_t f = 0; f < n; ++f) {
    const auto& b = box_[f];
    for (int32_t j = CellY(b[1]); j <= CellY(b[3]); ++j) {
      for (int32_t i = CellX(b[0]); i <= CellX(b[2]); ++i) {
        ids_[fill[static_cast<size_t>(j) * static_cast<size_t>(cells_x_) +
                  static_cast<size_t>(i)]++] = static_cast<int32_t>(f);
      }
    }
  }
}

}  // namespace terramesh::planning

namespace terramesh::planning {

FootprintGrid::FootprintGrid(const std::vector<Eigen::Vector3d>& points, double cell_m,
                             int32_t dense_min) {
  if (points.empty()) return;
  min_x_ = min_y_ = std::numeric_limits<double>::infinity();
  max_x_ = max_y_ = -std::numeric_limits<double>::infinity();
  for (const auto& p : points) {
    min_x_ = std::min(min_x_, p.x());
    min_y_ = std::min(min_y_, p.y());
    max_x_ = std::max(max_x_, p.x());
    max_y_ = std::max(max_y_, p.y());
  }
  const double w = std::max(max_x_ - min_x_, 1e-9), h = std::max(max_y_ - min_y_, 1e-9);
  cell_m_ = cell_m;
  const double max_cells = 4.0 * static_cast<double>(points.size()) + 16.0;
  while ((w / cell_m_ + 1.0) * (h / cell_m_ + 1.0) > max_cells) cell_m_ *= 1.5;
  inv_cell_m_ = 1.0 / cell_m_;
  cells_x_ = static_cast<int32_t>(std::floor(w / cell_m_)) + 1;
  cells_y_ = static_cast<int32_t>(std::floor(h / cell_m_)) + 1;
  const size_t cells = static_cast<size_t>(cells_x_) * static_cast<size_t>(cells_y_);
  begin_.assign(cells + 1, 0);
  std::vector<uint32_t> cell_of(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    cell_of[i] = static_cast<uint32_t>(static_cast<size_t>(CellY(points[i].y())) *
                                           static_cast<size_t>(cells_x_) +
                                       static_cast<size_t>(CellX(points[i].x())));
    ++begin_[cell_of[i] + 1];
  }
  for (size_t c = 0; c < cells; ++c) begin_[c + 1] += begin_[c];
  ids_.resize(points.size());
  std::vector<uint32_t> fill(begin_.begin(), begin_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) ids_[fill[cell_of[i]]++] = static_cast<int32_t>(i);
  sorted_.resize(points.size());
  for (size_t s = 0; s < points.size(); ++s) sorted_[s] = points[static_cast<size_t>(ids_[s])];
  dense_of_.assign(cells, -1);
  std::vector<uint32_t> dense_before(cells + 1, 0);
  for (size_t c = 0; c < cells; ++c) {
    dense_before[c + 1] = dense_before[c];
    if (begin_[c + 1] - begin_[c] < static_cast<uint32_t>(dense_min)) continue;
    ++dense_before[c + 1];
    DenseCell d;
    d.cx = min_x_ + (static_cast<double>(c % static_cast<size_t>(cells_x_)) + 0.5) * cell_m_;
    d.cy = min_y_ + (static_cast<double>(c / static_cast<size_t>(cells_x_)) + 0.5) * cell_m_;
    d.zmin = std::numeric_limits<double>::infinity();
    d.zmax = -d.zmin;
    for (uint32_t s = begin_[c]; s < begin_[c + 1]; ++s) {
      const double z = points[static_cast<size_t>(ids_[s])].z();
      d.zmin = std::min(d.zmin, z);
      d.zmax = std::max(d.zmax, z);
    }
    for (uint32_t s = begin_[c]; s < begin_[c + 1]; ++s) {
      const Eigen::Vector3d& p = points[static_cast<size_t>(ids_[s])];
      d.moments.Add(p.x() - d.cx, p.y() - d.cy, p.z() - d.zmin);
    }
    dense_of_[c] = static_cast<int32_t>(dense_.size());
    dense_.push_back(d);
  }
  cell_.resize(cells + 1);
  for (size_t c = 0; c <= cells; ++c) cell_[c] = {begin_[c], dense_before[c]};

  // ForEachInDisc's grid: m x m cells, m for about 2.5 non-dense points a cell at their mean
  // density over the bounding box, 1 <= m <= 4.
  size_t dense_points = 0;
  for (const DenseCell& d : dense_) dense_points += static_cast<size_t>(d.moments.n);
  const size_t sparse_points = points.size() - dense_points;
  const double density = static_cast<double>(std::max<size_t>(sparse_points, 1)) / (w * h);
  const auto m =
      static_cast<int32_t>(std::clamp(std::round(std::sqrt(2.5 / density) / cell_m_), 1.0, 4.0));
  sp_cell_m_ = m * cell_m_;
  sp_inv_m_ = 1.0 / sp_cell_m_;
  sp_x_ = (cells_x_ + m - 1) / m;
  sp_y_ = (cells_y_ + m - 1) / m;
  const size_t sp_cells = static_cast<size_t>(sp_x_) * static_cast<size_t>(sp_y_);
  std::vector<SparseCell> count(sp_cells + 1, SparseCell{0, 0});
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> sp_of(points.size(), kNone);
  for (size_t i = 0; i < points.size(); ++i) {
    if (dense_of_[cell_of[i]] >= 0) continue;
    sp_of[i] =
        static_cast<uint32_t>(static_cast<size_t>(Index(points[i].y(), min_y_, sp_inv_m_, sp_y_)) *
                                  static_cast<size_t>(sp_x_) +
                              static_cast<size_t>(Index(points[i].x(), min_x_, sp_inv_m_, sp_x_)));
    ++count[sp_of[i] + 1].points;
  }
  const size_t nx = static_cast<size_t>(cells_x_);
  auto coarse_of = [&](size_t c) {
    return (c / nx) / static_cast<size_t>(m) * static_cast<size_t>(sp_x_) +
           (c % nx) / static_cast<size_t>(m);
  };
  for (size_t c = 0; c < cells; ++c) {
    if (dense_of_[c] >= 0) ++count[coarse_of(c) + 1].dense;
  }
  for (size_t c = 0; c < sp_cells; ++c) {
    count[c + 1].points += count[c].points;
    count[c + 1].dense += count[c].dense;
  }
  sp_cell_ = count;
  // Three entries past the end: ForEachInDisc's runs may be read four at a time.
  px_.assign(points.size() + 3, 0.0);
  py_.assign(points.size() + 3, 0.0);
  pz_.assign(points.size() + 3, 0.0);
  auto put = [&](size_t s, const Eigen::Vector3d& p) {
    px_[s] = p.x();
    py_[s] = p.y();
    pz_[s] = p.z();
  };
  for (size_t i = 0; i < points.size(); ++i) {
    if (sp_of[i] != kNone) put(count[sp_of[i]].points++, points[i]);
  }
  sp_dense_.resize(dense_.size());
  auto next = static_cast<uint32_t>(sparse_points);
  for (size_t c = 0; c < cells; ++c) {
    const int32_t d = dense_of_[c];
    if (d < 0) continue;
    DenseCell& cell = dense_[static_cast<size_t>(d)];
    cell.begin = next;
    for (uint32_t s = begin_[c]; s < begin_[c + 1]; ++s) put(next++, sorted_[s]);
    cell.end = next;
    sp_dense_[count[coarse_of(c)].dense++] = cell;
  }
  // The dense cells' arrays; moments about the grid's corner at the points' mean height (sums of
  // a few thousand cells stay far inside double precision after the shift to a footprint centre).
  double zsum = 0.0;
  for (const auto& p : points) zsum += p.z();
  dense_origin_ = {min_x_, min_y_, zsum / static_cast<double>(points.size())};
  const size_t nd = sp_dense_.size(), stride = nd + 3;
  dense_values_.assign(14 * stride, 0.0);
  double* v = dense_values_.data();
  dense_soa_.cx = v;
  dense_soa_.cy = v + stride;
  dense_soa_.zmin = v + 2 * stride;
  dense_soa_.zmax = v + 3 * stride;
  for (size_t q = 0; q < 10; ++q) dense_soa_.m[q] = v + (4 + q) * stride;
  for (size_t d = 0; d < nd; ++d) {
    const DenseCell& cell = sp_dense_[d];
    v[d] = cell.cx;
    v[stride + d] = cell.cy;
    v[2 * stride + d] = cell.zmin;
    v[3 * stride + d] = cell.zmax;
    Moments o;
    o.AddShifted(cell.moments, cell.cx - dense_origin_.x(), cell.cy - dense_origin_.y(),
                 cell.zmin - dense_origin_.z());
    const double fields[10] = {o.n, o.sx, o.sy, o.sz, o.sxx, o.sxy, o.syy, o.sxz, o.syz, o.szz};
    for (size_t q = 0; q < 10; ++q) v[(4 + q) * stride + d] = fields[q];
  }
}

}  // namespace terramesh::planning
