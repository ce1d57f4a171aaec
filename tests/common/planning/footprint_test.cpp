// The first-plan speed work (docs/bench/planning.md §Whole plans) must not change what the planner
// decides. CostModel sums the footprint moments four lanes at a time and takes its points from
// another layout than the computation kept in footprint_reference.hpp (the oracle), so the
// statistics may differ in the last bits: every face must take the same points (counts equal),
// its tilt, step and roughness must agree within kTol, its verdict must be the same unless a
// reference statistic lies within kTol of its limit (counted: none on these meshes), and every
// edge cost must agree within kTol relative. Meshes that exercise every path of the footprint:
// vertex mode on the simulator's ground with rocks, dense cells taken whole (and point by point
// where partly above the clearance), face mode where faces outgrow the footprint, coordinates in
// UTM metres, and several footprint radii, clearances and cost terms.
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/planning/cost_model.hpp"
#include "common/sim/world.hpp"
#include "tests/common/planning/footprint_reference.hpp"

namespace terramesh::planning {
namespace {

// A scan-like mesh: columns and rows spaced 5 % and 8 % further apart each (from 1 cm, points
// hundreds to a 0.1 m cell, to over a metre, faces larger than the footprint), random diagonals,
// small jitter, rolling heights, a boulder, and a few spikes 2 m tall (dense cells partly above the
// clearance).
TriangleMesh GradedMesh(double x0, double y0, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> xs{0.0}, ys{0.0};
  while (xs.size() < 104) xs.push_back(xs.back() + 0.01 * std::pow(1.05, xs.size()));
  while (ys.size() < 67) ys.push_back(ys.back() + 0.01 * std::pow(1.08, ys.size()));
  const int32_t cols = static_cast<int32_t>(xs.size()), rows = static_cast<int32_t>(ys.size());
  TriangleMesh m;
  for (int32_t j = 0; j < rows; ++j) {
    const double y = ys[static_cast<size_t>(j)];
    for (int32_t i = 0; i < cols; ++i) {
      const double jit = 0.2 * std::min(0.01, xs[static_cast<size_t>(std::max(0, i - 1))]);
      const double x = xs[static_cast<size_t>(i)] + (i > 0 && i + 1 < cols ? jit * u(rng) : 0.0);
      double z = 0.4 * std::sin(0.5 * x) * std::cos(0.9 * y) + 0.01 * u(rng);
      const double bx = x - 1.2, by = y - 1.0;
      if (bx * bx + by * by < 0.04) z += 0.35;
      if ((rng() % 997) == 0) z += 2.0;
      m.vertices.emplace_back(x0 + x, y0 + y, z);
    }
  }
  auto id = [cols](int32_t i, int32_t j) { return j * cols + i; };
  for (int32_t j = 0; j + 1 < rows; ++j) {
    for (int32_t i = 0; i + 1 < cols; ++i) {
      const int32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (rng() & 1u) {
        m.faces.push_back({a, b, c});
        m.faces.push_back({a, c, d});
      } else {
        m.faces.push_back({a, b, d});
        m.faces.push_back({b, c, d});
      }
    }
  }
  return m;
}

TriangleMesh SimGround() {
  sim::WorldConfig config;
  config.seed = 9;
  config.size_m = 20.0;
  config.crater_max_diameter_m = 6.0;
  config.crater_count = 2;
  config.rock_abundance_k = 0.12;
  config.cliff_enabled = false;
  config.overhang_enabled = false;
  return sim::GenerateWorld(config).value().mesh;
}

struct Coverage {
  int64_t faces = 0, face_mode = 0, safe = 0, unsafe = 0, finite_edges = 0;
};

// Last-bit differences of sums of a few thousand terms of |x| <= 10 m (about the centre) are
// below 1e-12; the float statistics round at 6e-8 relative. 1e-6 (m, rad, relative) is far above
// both and far below any difference a wrong point, cell or bound makes (>= 1e-4 on these meshes).
constexpr double kTol = 1e-6;

bool Near(double a, double b, double tol) { return std::abs(a - b) <= tol; }

// Compares every verdict, footprint and edge cost of a fresh CostModel with the reference, the
// faces requested in a shuffled order (the lazy caches must not depend on it).
Coverage ExpectWithinRounding(const TerrainGraph& g, const std::string& spec) {
  const CostProfile profile = ParseCostProfile(spec).value();
  const HardLimits& lim = profile.limits;
  CostModel model(g, profile);
  std::vector<int32_t> order(static_cast<size_t>(g.face_count()));
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int32_t>(i);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(3));
  std::vector<FaceVerdict> verdict(order.size());
  std::vector<FootprintStats> footprint(order.size());
  Coverage cov;
  int64_t mismatches = 0, at_limit = 0;
  for (int32_t f : order) {
    FootprintStats& want = footprint[static_cast<size_t>(f)];
    verdict[static_cast<size_t>(f)] = reference::ComputeVerdict(g, lim, f, &want);
    const FaceVerdict v = model.Verdict(f);
    const FootprintStats& got = model.Footprint(f);
    const bool near_limit = Near(want.tilt_rad, lim.max_slope_rad, kTol) ||
                            Near(want.step_m, lim.max_step_m, kTol) ||
                            Near(want.roughness_m, lim.max_roughness_m, kTol);
    const bool same_verdict = v == verdict[static_cast<size_t>(f)];
    if (!same_verdict && near_limit) ++at_limit;
    const bool same = (same_verdict || near_limit) && Near(got.tilt_rad, want.tilt_rad, kTol) &&
                      Near(got.step_m, want.step_m, kTol) &&
                      Near(got.roughness_m, want.roughness_m, kTol) && got.faces == want.faces &&
                      got.points == want.points;
    if (!same && ++mismatches <= 5) {
      ADD_FAILURE() << spec << " face " << f << " at " << g.Centroid(f).transpose() << ": verdict "
                    << ToString(v) << " / " << ToString(verdict[static_cast<size_t>(f)])
                    << ", tilt " << got.tilt_rad << " / " << want.tilt_rad << ", step "
                    << got.step_m << " / " << want.step_m << ", roughness " << got.roughness_m
                    << " / " << want.roughness_m << ", points " << got.points << " / "
                    << want.points << ", faces " << got.faces << " / " << want.faces;
    }
    ++cov.faces;
    cov.face_mode += want.faces > 0 ? 1 : 0;
    (v == FaceVerdict::kSafe ? cov.safe : cov.unsafe) += 1;
  }
  EXPECT_EQ(mismatches, 0) << spec;
  EXPECT_EQ(at_limit, 0) << spec << ": faces whose verdict flipped at a limit";
  // Edge costs through every access path the searches use.
  std::vector<int32_t> edges(static_cast<size_t>(g.edge_count()));
  for (size_t i = 0; i < edges.size(); ++i) edges[i] = static_cast<int32_t>(i);
  std::shuffle(edges.begin(), edges.end(), std::mt19937_64(5));
  for (size_t i = 0; i < edges.size(); ++i) {
    const int32_t e = edges[i];
    const float want = reference::ComputeEdgeCost(g, profile, verdict, footprint, e);
    const GraphEdge& ge = g.edge(e);
    float got = 0.0f;
    if (i % 3 == 0) {
      got = model.EdgeCost(e);
    } else if (i % 3 == 1) {
      got = model.SlotCost(g.EdgeSlots(e)[1]);
    } else if (model.flat()) {
      const CostModel::FlatFace& ff = model.flat_faces()[ge.face_a];
      int k = 0;
      while (ff.neighbor[k] != ge.face_b) ++k;
      got = model.FlatCost(ge.face_a, k);
    } else {
      got = model.EdgeCost(e);
    }
    const bool same = std::isfinite(want)
                          ? std::isfinite(got) && Near(got, want, kTol * (1.0 + std::abs(want)))
                          : got == want;
    if (!same) {
      ADD_FAILURE() << spec << " edge " << e << ": " << got << " / " << want;
      return cov;
    }
    cov.finite_edges += std::isfinite(want) ? 1 : 0;
  }
  // Every cache agrees once filled (the same model: bit for bit).
  const std::vector<float>& all = model.AllEdgeCosts();
  for (int32_t e = 0; e < g.edge_count(); ++e) {
    const float c = model.EdgeCost(e);
    EXPECT_EQ(std::memcmp(&c, &all[static_cast<size_t>(e)], sizeof(float)), 0);
    for (uint32_t s : g.EdgeSlots(e)) {
      const float cs = model.SlotCost(s);
      EXPECT_EQ(std::memcmp(&c, &cs, sizeof(float)), 0) << "edge " << e;
    }
  }
  return cov;
}

TEST(FootprintEquivalence, SimulatedGroundWithRocks) {
  auto g = TerrainGraph::Build(SimGround());
  ASSERT_TRUE(g.ok()) << g.error().ToString();
  ASSERT_TRUE(g->multi_level());  // rocks as closed meshes
  for (const char* spec :
       {"distance_slope", "weighted:w_roughness=1,w_triangle_slope=1,footprint_radius_m=0.5",
        "distance:clearance_m=0.2,max_step_m=0.1", "distance:footprint_radius_m=0"}) {
    const Coverage cov = ExpectWithinRounding(*g, spec);
    EXPECT_GT(cov.safe, 1000) << spec;
    EXPECT_GT(cov.finite_edges, 1000) << spec;
    if (std::string(spec) == "distance_slope") {
      EXPECT_GT(cov.unsafe, 100) << spec;
    }
  }
}

TEST(FootprintEquivalence, GradedScanLikeMeshInEveryMode) {
  for (auto [x0, y0] : {std::pair{0.0, 0.0}, std::pair{512345.25, 4012345.75}}) {
    auto g = TerrainGraph::Build(GradedMesh(x0, y0, 11));
    ASSERT_TRUE(g.ok()) << g.error().ToString();
    ASSERT_GT(g->VertexGrid(0.1).dense_cell_count(), 100u);
    for (const char* spec : {"distance_slope", "roughness:footprint_radius_m=0.3,clearance_m=0.5",
                             "weighted:w_roughness=2,footprint_radius_m=1.2,max_step_m=0.2"}) {
      const Coverage cov = ExpectWithinRounding(*g, spec);
      EXPECT_GT(cov.face_mode, 100) << spec << " at x0 " << x0;
      EXPECT_GT(cov.safe, 100) << spec << " at x0 " << x0;
      EXPECT_GT(cov.unsafe, 10) << spec << " at x0 " << x0;
    }
  }
}

}  // namespace
}  // namespace terramesh::planning
