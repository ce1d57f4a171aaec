#include "common/planning/terrain_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "common/planning/boost_graph_internal.hpp"

namespace terramesh::planning {

TerrainGraph::TerrainGraph(TerrainGraph&&) noexcept = default;
TerrainGraph& TerrainGraph::operator=(TerrainGraph&&) noexcept = default;
TerrainGraph::~TerrainGraph() = default;

Result<TerrainGraph> TerrainGraph::Build(TriangleMesh mesh) {
  TM_RETURN_IF_ERROR(mesh.Validate());
  if (mesh.faces.empty()) return InvalidArgument("planning mesh has no faces");
  if (mesh.faces.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max() / 4)) {
    return InvalidArgument("planning mesh has " + std::to_string(mesh.faces.size()) +
                           " faces, more than the graph's int32 ids allow");
  }
  TerrainGraph g;
  g.mesh_ = std::move(mesh);
  const size_t n = g.mesh_.faces.size();

  g.centroid_.resize(n);
  g.normal_.resize(n);
  g.slope_rad_.resize(n);
  g.min_z_m_ = std::numeric_limits<double>::infinity();
  g.max_z_m_ = -std::numeric_limits<double>::infinity();
  for (const auto& v : g.mesh_.vertices) {
    g.min_z_m_ = std::min(g.min_z_m_, v.z());
    g.max_z_m_ = std::max(g.max_z_m_, v.z());
  }
  for (size_t f = 0; f < n; ++f) {
    g.centroid_[f] = g.mesh_.FaceCentroid(f);
    g.normal_[f] = g.mesh_.FaceNormal(f);
    const bool degenerate = g.normal_[f].squaredNorm() == 0.0;
    const double nz = std::clamp(g.normal_[f].z(), -1.0, 1.0);
    g.slope_rad_[f] = static_cast<float>(degenerate ? 0.5 * 3.14159265358979323846 : std::acos(nz));
    if (!degenerate && nz <= 1e-9) g.multi_level_ = true;
  }

  // FacesNear's coarse count of the face centres.
  if (n > 0) {
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    for (const Eigen::Vector3d& c : g.centroid_) {
      x0 = std::min(x0, c.x()), x1 = std::max(x1, c.x());
      y0 = std::min(y0, c.y()), y1 = std::max(y1, c.y());
    }
    g.density_x0_ = x0, g.density_y0_ = y0;
    g.density_cell_m_ = std::max({x1 - x0, y1 - y0, 1e-9}) / kDensityCells;
    auto cells = [&](double extent) {
      return std::min(kDensityCells, static_cast<int32_t>(extent / g.density_cell_m_) + 1);
    };
    g.density_nx_ = cells(x1 - x0), g.density_ny_ = cells(y1 - y0);
    const auto row = static_cast<size_t>(g.density_nx_) + 1;
    g.density_sat_.assign(row * (static_cast<size_t>(g.density_ny_) + 1), 0);
    for (const Eigen::Vector3d& c : g.centroid_) {
      const auto i = static_cast<size_t>(
          std::clamp(static_cast<int32_t>((c.x() - x0) / g.density_cell_m_), 0, g.density_nx_ - 1));
      const auto j = static_cast<size_t>(
          std::clamp(static_cast<int32_t>((c.y() - y0) / g.density_cell_m_), 0, g.density_ny_ - 1));
      ++g.density_sat_[(j + 1) * row + i + 1];
    }
    for (size_t j = 1; j <= static_cast<size_t>(g.density_ny_); ++j) {
      for (size_t i = 1; i < row; ++i) {
        g.density_sat_[j * row + i] += g.density_sat_[(j - 1) * row + i] +
                                       g.density_sat_[j * row + i - 1] -
                                       g.density_sat_[(j - 1) * row + i - 1];
      }
    }
  }

  // Half-edges sorted by their vertex pair; a run of k >= 2 equal pairs is one shared edge.
  struct HalfEdge {
    int32_t lo, hi, face;
    int32_t k;
  };
  std::vector<HalfEdge> half;
  half.reserve(n * 3);
  for (size_t f = 0; f < n; ++f) {
    const Face& t = g.mesh_.faces[f];
    for (int32_t k = 0; k < 3; ++k) {
      const int32_t a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      if (a == b) continue;
      half.push_back({std::min(a, b), std::max(a, b), static_cast<int32_t>(f), k});
    }
  }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.face < y.face;
  });
  g.face_neighbor_.assign(n, {kNoNeighbor, kNoNeighbor, kNoNeighbor});
  std::vector<std::pair<uint32_t, uint32_t>> directed;
  std::vector<BoostEdgeProperty> props;
  directed.reserve(n * 3);
  props.reserve(n * 3);
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi) ++j;
    const bool manifold = j - i == 2;
    for (size_t a = i; a < j; ++a) {
      for (size_t b = a + 1; b < j; ++b) {
        if (half[a].face == half[b].face) continue;
        const int32_t e = static_cast<int32_t>(g.edges_.size());
        g.edges_.push_back({half[a].face, half[b].face, half[a].lo, half[a].hi});
        directed.emplace_back(static_cast<uint32_t>(half[a].face),
                              static_cast<uint32_t>(half[b].face));
        props.push_back({e});
        directed.emplace_back(static_cast<uint32_t>(half[b].face),
                              static_cast<uint32_t>(half[a].face));
        props.push_back({e});
      }
      if (j - i > 1) {
        g.face_neighbor_[static_cast<size_t>(half[a].face)][static_cast<size_t>(half[a].k)] =
            manifold ? half[a == i ? i + 1 : i].face : kNonManifold;
      }
    }
    i = j;
  }
  g.boost_ = std::make_unique<BoostGraph>(
      BoostGraph{BoostCsr(boost::edges_are_unsorted_multi_pass, directed.begin(), directed.end(),
                          props.begin(), static_cast<uint32_t>(n))});
  const BoostCsr& csr = g.boost_->graph;
  g.row_start_ = csr.m_forward.m_rowstart.data();
  g.column_ = csr.m_forward.m_column.data();
  g.slot_edge_.resize(csr.m_forward.m_column.size());
  g.edge_slots_.assign(g.edges_.size(), {0u, 0u});
  for (uint32_t v = 0; v < n; ++v) {
    for (auto [it, end] = boost::out_edges(v, csr); it != end; ++it) {
      const auto slot = static_cast<uint32_t>(boost::get(boost::edge_index, csr, *it));
      const int32_t e = csr[*it].edge;
      g.slot_edge_[slot] = e;
      const GraphEdge& ge = g.edges_[static_cast<size_t>(e)];
      g.edge_slots_[static_cast<size_t>(e)][v == static_cast<uint32_t>(ge.face_a) ? 0 : 1] = slot;
    }
  }
  g.min_centre_distance_m_ = g.edges_.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (const GraphEdge& ge : g.edges_) {
    g.min_centre_distance_m_ =
        std::min(g.min_centre_distance_m_, (g.Centroid(ge.face_a) - g.Centroid(ge.face_b)).norm());
  }
  g.component_count_ = g.ConnectedComponents(&g.component_);
  std::vector<int32_t> sizes(static_cast<size_t>(g.component_count_), 0);
  for (int32_t c : g.component_) ++sizes[static_cast<size_t>(c)];
  g.largest_component_ =
      static_cast<int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  return g;
}

int64_t TerrainGraph::FacesNear(double x0, double y0, double x1, double y1) const {
  if (density_nx_ == 0 || !(x0 <= x1) || !(y0 <= y1)) return 0;
  const double gx1 = density_x0_ + density_nx_ * density_cell_m_;
  const double gy1 = density_y0_ + density_ny_ * density_cell_m_;
  if (x1 < density_x0_ || y1 < density_y0_ || x0 > gx1 || y0 > gy1) return 0;
  auto index = [&](double v, double origin, int32_t cells) {
    const double t = (v - origin) / density_cell_m_;
    return static_cast<size_t>(
        t <= 0.0 ? 0 : std::min(cells - 1, static_cast<int32_t>(std::min(t, 1e9))));
  };
  const size_t i0 = index(x0, density_x0_, density_nx_), i1 = index(x1, density_x0_, density_nx_);
  const size_t j0 = index(y0, density_y0_, density_ny_), j1 = index(y1, density_y0_, density_ny_);
  const size_t row = static_cast<size_t>(density_nx_) + 1;
  auto at = [&](size_t j, size_t i) { return static_cast<int64_t>(density_sat_[j * row + i]); };
  return at(j1 + 1, i1 + 1) - at(j0, i1 + 1) - at(j1 + 1, i0) + at(j0, i0);
}

const FootprintGrid& TerrainGraph::VertexGrid(double cell_m) const {
  auto& slot = vertex_grids_[cell_m];
  if (!slot) slot = std::make_unique<FootprintGrid>(mesh_.vertices, cell_m);
  return *slot;
}

int32_t TerrainGraph::EdgeBetween(int32_t f, int32_t g) const {
  for (uint32_t s = row_start_[f]; s < row_start_[f + 1]; ++s) {
    if (static_cast<int32_t>(column_[s]) == g) return slot_edge_[s];
  }
  return -1;
}

Eigen::Vector3d TerrainGraph::EdgeMidpoint(int32_t e) const {
  const GraphEdge& ge = edge(e);
  return 0.5 * (mesh_.vertices[static_cast<size_t>(ge.vertex_a)] +
                mesh_.vertices[static_cast<size_t>(ge.vertex_b)]);
}

double TerrainGraph::HeightOnFace(int32_t f, double x_m, double y_m) const {
  const Eigen::Vector3d& n = Normal(f);
  const Eigen::Vector3d& c = Centroid(f);
  if (std::abs(n.z()) < 1e-12) return c.z();
  return c.z() - (n.x() * (x_m - c.x()) + n.y() * (y_m - c.y())) / n.z();
}

const FaceGrid& TerrainGraph::Grid() const {
  if (!grid_) grid_ = std::make_unique<FaceGrid>(mesh_);
  return *grid_;
}

int32_t TerrainGraph::ConnectedComponents(std::vector<int32_t>* component) const {
  const size_t n = mesh_.faces.size();
  component->assign(n, -1);
  std::vector<int32_t> stack;
  int32_t count = 0;
  for (size_t s = 0; s < n; ++s) {
    if ((*component)[s] >= 0) continue;
    (*component)[s] = count;
    stack.push_back(static_cast<int32_t>(s));
    while (!stack.empty()) {
      const int32_t f = stack.back();
      stack.pop_back();
      for (uint32_t k = row_start_[f]; k < row_start_[f + 1]; ++k) {
        const auto g = static_cast<size_t>(column_[k]);
        if ((*component)[g] < 0) {
          (*component)[g] = count;
          stack.push_back(static_cast<int32_t>(g));
        }
      }
    }
    ++count;
  }
  return count;
}

size_t TerrainGraph::MemoryBytes() const {
  const BoostCsr& csr = boost_->graph;
  return csr.m_forward.m_rowstart.capacity() * sizeof(uint32_t) +
         csr.m_forward.m_column.capacity() * sizeof(uint32_t) +
         csr.m_forward.m_column.capacity() * sizeof(BoostEdgeProperty) +
         slot_edge_.capacity() * sizeof(int32_t) + edges_.capacity() * sizeof(GraphEdge) +
         edge_slots_.capacity() * sizeof(edge_slots_[0]) +
         face_neighbor_.capacity() * sizeof(face_neighbor_[0]) +
         centroid_.capacity() * sizeof(Eigen::Vector3d) +
         normal_.capacity() * sizeof(Eigen::Vector3d) + slope_rad_.capacity() * sizeof(float) +
         component_.capacity() * sizeof(int32_t) + density_sat_.capacity() * sizeof(uint32_t);
}

}  // namespace terramesh::planning
