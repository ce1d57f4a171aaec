// The triangle graph: counts on grids with known answers, agreement with the core's face
// adjacency, non-manifold edges, components, per-face geometry on planes.
#include "common/planning/terrain_graph.hpp"

#include <cmath>
#include <random>
#include <utility>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/core/pose.hpp"
#include "tests/common/planning/test_meshes.hpp"

namespace terramesh::planning {
namespace {

TEST(TerrainGraph, GridHasTheCountedFacesAndEdges) {
  for (auto [c, r] : {std::pair{5, 4}, std::pair{2, 2}, std::pair{17, 9}}) {
    auto g = TerrainGraph::Build(test::GridMesh(c, r, 1.0, [](double, double) { return 0.0; }));
    ASSERT_TRUE(g.ok()) << g.error().ToString();
    EXPECT_EQ(g->face_count(), 2 * (c - 1) * (r - 1));
    // Interior edges: one diagonal per cell, plus the rows and columns between cells.
    EXPECT_EQ(g->edge_count(), (c - 1) * (r - 1) + (c - 1) * (r - 2) + (c - 2) * (r - 1));
    int64_t degree_sum = 0;
    for (int32_t f = 0; f < g->face_count(); ++f) {
      EXPECT_LE(g->Degree(f), 3);
      degree_sum += g->Degree(f);
    }
    EXPECT_EQ(degree_sum, 2 * g->edge_count());
  }
}

TEST(TerrainGraph, AdjacencyAgreesWithCoreFaceAdjacencyAndIsSymmetric) {
  const TriangleMesh mesh = test::RandomMesh(13, 11, 1.0, 0.5, 0.1, 7);
  const auto adjacency = FaceAdjacency(mesh);
  auto g = TerrainGraph::Build(mesh);
  ASSERT_TRUE(g.ok());
  for (int32_t f = 0; f < g->face_count(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t n = adjacency[static_cast<size_t>(f)][static_cast<size_t>(k)];
      EXPECT_EQ(g->NeighborAcross(f, k), n) << "face " << f << " edge " << k;
      if (n >= 0) {
        const int32_t e = g->EdgeBetween(f, n);
        ASSERT_GE(e, 0);
        EXPECT_EQ(e, g->EdgeBetween(n, f));
        const GraphEdge& ge = g->edge(e);
        EXPECT_EQ(std::min(f, n), ge.face_a);
        EXPECT_EQ(std::max(f, n), ge.face_b);
        // The shared mesh edge is edge k of face f.
        const Face& t = mesh.faces[static_cast<size_t>(f)];
        const int32_t a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
        EXPECT_EQ(std::min(a, b), ge.vertex_a);
        EXPECT_EQ(std::max(a, b), ge.vertex_b);
      }
    }
  }
}

TEST(TerrainGraph, NonManifoldEdgeConnectsEveryPair) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};  // three faces on edge (0, 1)
  auto g = TerrainGraph::Build(m);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->edge_count(), 3);
  EXPECT_GE(g->EdgeBetween(0, 1), 0);
  EXPECT_GE(g->EdgeBetween(0, 2), 0);
  EXPECT_GE(g->EdgeBetween(1, 2), 0);
  EXPECT_EQ(g->NeighborAcross(0, 0), kNonManifold);
  EXPECT_TRUE(g->multi_level());  // face 2 is vertical
}

TEST(TerrainGraph, ComponentsOfTwoSeparateGrids) {
  TriangleMesh a = test::GridMesh(4, 4, 1.0, [](double, double) { return 0.0; });
  const TriangleMesh b = test::GridMesh(
      3, 5, 1.0, [](double, double) { return 0.0; }, nullptr, 10.0, 0.0);
  const auto offset = static_cast<int32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Face f : b.faces) a.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  auto g = TerrainGraph::Build(a);
  ASSERT_TRUE(g.ok());
  std::vector<int32_t> comp;
  EXPECT_EQ(g->ConnectedComponents(&comp), 2);
  EXPECT_EQ(comp.front(), 0);
  EXPECT_EQ(comp.back(), 1);
  EXPECT_EQ(std::count(comp.begin(), comp.end(), 0), 18);
}

TEST(TerrainGraph, FaceGeometryOnAnInclinedPlane) {
  const double slope = DegToRad(30.0);
  auto g = TerrainGraph::Build(
      test::GridMesh(6, 6, 0.5, [&](double x, double) { return std::tan(slope) * x; }));
  ASSERT_TRUE(g.ok());
  EXPECT_FALSE(g->multi_level());
  for (int32_t f = 0; f < g->face_count(); ++f) {
    EXPECT_NEAR(g->SlopeRad(f), slope, 1e-7);  // stored as float
    const Eigen::Vector3d& c = g->Centroid(f);
    EXPECT_NEAR(c.z(), std::tan(slope) * c.x(), 1e-12);
    EXPECT_NEAR(g->HeightOnFace(f, c.x() + 0.1, c.y()), std::tan(slope) * (c.x() + 0.1), 1e-12);
  }
  EXPECT_NEAR(g->max_z_m() - g->min_z_m(), std::tan(slope) * 2.5, 1e-12);
}

// FacesNear against a brute-force count of the face centres: never below the count in the box,
// never above the count in the box widened by one density cell; 0 off the mesh.
TEST(TerrainGraph, FacesNearBracketsTheCentresInTheBox) {
  auto g = TerrainGraph::Build(test::RandomMesh(60, 35, 0.7, 0.2, 0.3, 5));
  ASSERT_TRUE(g.ok()) << g.error().ToString();
  auto count = [&](double x0, double y0, double x1, double y1) {
    int64_t n = 0;
    for (int32_t f = 0; f < g->face_count(); ++f) {
      const Eigen::Vector3d& c = g->Centroid(f);
      n += c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1;
    }
    return n;
  };
  const double cell = g->density_cell_m();
  EXPECT_GT(cell, 0.0);
  EXPECT_EQ(g->FacesNear(-1e3, -1e3, 1e3, 1e3), g->face_count());
  EXPECT_EQ(g->FacesNear(100.0, 100.0, 120.0, 130.0), 0);
  EXPECT_EQ(g->FacesNear(5.0, 5.0, 4.0, 6.0), 0);  // empty box
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 44.0);
  int nonempty = 0;
  for (int q = 0; q < 300; ++q) {
    double x0 = u(rng), x1 = u(rng), y0 = u(rng), y1 = u(rng);
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    const int64_t got = g->FacesNear(x0, y0, x1, y1);
    EXPECT_GE(got, count(x0, y0, x1, y1)) << x0 << " " << y0 << " " << x1 << " " << y1;
    EXPECT_LE(got, count(x0 - cell, y0 - cell, x1 + cell, y1 + cell))
        << x0 << " " << y0 << " " << x1 << " " << y1;
    nonempty += got > 0;
  }
  EXPECT_GT(nonempty, 100);
}

TEST(TerrainGraph, RejectsBadMeshes) {
  TriangleMesh m;
  EXPECT_FALSE(TerrainGraph::Build(m).ok());
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 3}};
  auto g = TerrainGraph::Build(m);
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.error().message, ::testing::HasSubstr("face 0"));
  m.faces = {{0, 1, 2}};
  m.vertices[1].x() = std::nan("");
  EXPECT_FALSE(TerrainGraph::Build(m).ok());
}

}  // namespace
}  // namespace terramesh::planning
