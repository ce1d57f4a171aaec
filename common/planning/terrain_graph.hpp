// The planning graph of a terrain mesh (seed §4): a vertex per triangle, an undirected edge per
// shared triangle edge. The graph is a Boost Graph Library compressed-sparse-row graph holding
// both directions of every edge (BGL's CSR has no undirected variant); the searches of search.hpp
// read its row-start / column arrays directly. Per-face geometry (centre, normal, slope) is
// computed once here; costs live in CostModel. docs/planning.md §Graph.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/core/triangle_mesh.hpp"
#include "common/planning/face_grid.hpp"

namespace terramesh::planning {

struct GraphEdge {
  int32_t face_a = 0, face_b = 0;      // face_a < face_b
  int32_t vertex_a = 0, vertex_b = 0;  // the shared mesh edge
};

class TerrainGraph {
 public:
  // Validates the mesh (indices, finiteness) and builds the graph: O(F log F). An edge shared by
  // more than two faces connects every pair of them. Faces must share vertex indices to connect.
  static Result<TerrainGraph> Build(TriangleMesh mesh);

  TerrainGraph(TerrainGraph&&) noexcept;
  TerrainGraph& operator=(TerrainGraph&&) noexcept;
  ~TerrainGraph();

  const TriangleMesh& mesh() const { return mesh_; }
  int32_t face_count() const { return static_cast<int32_t>(mesh_.faces.size()); }
  int32_t edge_count() const { return static_cast<int32_t>(edges_.size()); }

  // Adjacency in CSR form (BGL's own arrays): the neighbours of face f are
  // column()[row_start()[f] .. row_start()[f + 1]), and slot_edge()[slot] is the undirected edge.
  const uint32_t* row_start() const { return row_start_; }
  const uint32_t* column() const { return column_; }
  const int32_t* slot_edge() const { return slot_edge_.data(); }
  int32_t Degree(int32_t f) const {
    return static_cast<int32_t>(row_start_[f + 1] - row_start_[f]);
  }
  // The two CSR slots (one per direction) of undirected edge e.
  const std::array<uint32_t, 2>& EdgeSlots(int32_t e) const {
    return edge_slots_[static_cast<size_t>(e)];
  }
  // The undirected edge joining faces f and g, or -1 when they are not adjacent.
  int32_t EdgeBetween(int32_t f, int32_t g) const;
  const GraphEdge& edge(int32_t e) const { return edges_[static_cast<size_t>(e)]; }
  Eigen::Vector3d EdgeMidpoint(int32_t e) const;

  // The neighbour of face f across its mesh edge (v[k], v[k+1]): kNoNeighbor on a boundary,
  // kNonManifold where more than two faces share the edge.
  int32_t NeighborAcross(int32_t f, int k) const {
    return face_neighbor_[static_cast<size_t>(f)][static_cast<size_t>(k)];
  }

  const Eigen::Vector3d& Centroid(int32_t f) const { return centroid_[static_cast<size_t>(f)]; }
  const Eigen::Vector3d& Normal(int32_t f) const { return normal_[static_cast<size_t>(f)]; }
  // acos(n_z) in [0, pi]; pi/2 for a degenerate face.
  double SlopeRad(int32_t f) const { return slope_rad_[static_cast<size_t>(f)]; }
  // Height of face f's plane at (x, y); the centroid height for a vertical face.
  double HeightOnFace(int32_t f, double x_m, double y_m) const;

  double min_z_m() const { return min_z_m_; }
  // The shortest distance between the centres of two adjacent faces (0 with no edge): with a
  // distance weight w, every move costs at least w times this (CostModel::MinMoveCost).
  double min_centre_distance_m() const { return min_centre_distance_m_; }
  double max_z_m() const { return max_z_m_; }
  // True when some non-degenerate face is vertical or faces down, so that the mesh may hold more
  // than one surface over a point (rocks, overhangs): point location then needs z to choose.
  bool multi_level() const { return multi_level_; }

  // About how many faces have their centre in [x0, x1] x [y0, y1], in O(1): the centres are
  // counted, with the graph, in a coarse grid of at most kDensityCells x kDensityCells cells over
  // the mesh, and every cell the box overlaps counts whole (so the count is at least the exact
  // one and at most that of the box widened by density_cell_m() on each side).
  // ChooseSearchDirection's measure of how dense the mesh is around a point.
  int64_t FacesNear(double x0, double y0, double x1, double y1) const;
  static constexpr int32_t kDensityCells = 128;
  double density_cell_m() const { return density_cell_m_; }

  // The face bounding-box grid (built on first use; not thread-safe).
  const FaceGrid& Grid() const;
  // The footprint index of the mesh vertices with the given cell size (built on first use of each
  // size; not thread-safe).
  const FootprintGrid& VertexGrid(double cell_m) const;

  // Connected components of the graph: the component id of every face, ids 0..count-1.
  int32_t ConnectedComponents(std::vector<int32_t>* component) const;
  // The same, computed once at Build: the component of face f and the largest component's id.
  int32_t Component(int32_t f) const { return component_[static_cast<size_t>(f)]; }
  int32_t largest_component() const { return largest_component_; }
  int32_t component_count() const { return component_count_; }

  // Bytes held by the graph and its per-face geometry (not the mesh, not the lazy grid).
  size_t MemoryBytes() const;

  // The BGL graph itself, for the Boost searches (search.cpp); opaque here.
  struct BoostGraph;
  const BoostGraph& boost_graph() const { return *boost_; }

 private:
  TerrainGraph() = default;

  TriangleMesh mesh_;
  std::unique_ptr<BoostGraph> boost_;
  const uint32_t* row_start_ = nullptr;
  const uint32_t* column_ = nullptr;
  std::vector<int32_t> slot_edge_;
  std::vector<std::array<uint32_t, 2>> edge_slots_;
  std::vector<GraphEdge> edges_;
  std::vector<std::array<int32_t, 3>> face_neighbor_;
  std::vector<Eigen::Vector3d> centroid_;
  std::vector<Eigen::Vector3d> normal_;
  std::vector<float> slope_rad_;
  double min_z_m_ = 0.0, max_z_m_ = 0.0;
  double min_centre_distance_m_ = 0.0;
  bool multi_level_ = false;
  // FacesNear's grid: a (nx + 1) x (ny + 1) summed-area table of the centre counts.
  double density_x0_ = 0.0, density_y0_ = 0.0, density_cell_m_ = 1.0;
  int32_t density_nx_ = 0, density_ny_ = 0;
  std::vector<uint32_t> density_sat_;
  std::vector<int32_t> component_;
  int32_t largest_component_ = 0, component_count_ = 0;
  mutable std::unique_ptr<FaceGrid> grid_;
  mutable std::map<double, std::unique_ptr<FootprintGrid>> vertex_grids_;
};

}  // namespace terramesh::planning
