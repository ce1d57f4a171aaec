// Decimation (seed §2.3 + the edge/boundary criterion and error bound it lacks): the bound holds
// for every input vertex, no flips, no non-manifold edges, boundaries and features kept. Every
// property is checked for both decimators: the paper's vertex decimation (Schroeder) and the
// quadric edge collapse.
#include "common/terrain/decimation.hpp"

#include <set>

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/terrain/mesh_distance.hpp"
#include "common/terrain/quadric_decimation.hpp"

namespace terramesh::terrain {
namespace {

// A height field z = h(x, y) on an n x n grid of spacing s, faces counter-clockwise from above.
template <class H>
TriangleMesh GridMesh(int n, double s, H h, double sy = 0.0) {
  if (sy <= 0.0) sy = s;
  TriangleMesh m;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) m.vertices.emplace_back(i * s, j * sy, h(i * s, j * sy));
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int32_t a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  }
  m.face_source.resize(m.faces.size());
  for (size_t f = 0; f < m.faces.size(); ++f) m.face_source[f] = static_cast<int32_t>(f);
  return m;
}

struct Segment {
  Eigen::Vector3d a, b;
};
std::vector<Segment> BoundarySegments(const TriangleMesh& m) {
  std::vector<Segment> out;
  const auto adj = FaceAdjacency(m);
  for (size_t f = 0; f < m.faces.size(); ++f) {
    for (size_t k = 0; k < 3; ++k) {
      if (adj[f][k] == kNoNeighbor) {
        out.push_back({m.vertices[static_cast<size_t>(m.faces[f][k])],
                       m.vertices[static_cast<size_t>(m.faces[f][(k + 1) % 3])]});
      }
    }
  }
  return out;
}
double DistanceToSegments(const Eigen::Vector3d& p, const std::vector<Segment>& segs) {
  double best = 1e300;
  for (const Segment& s : segs) {
    const Eigen::Vector3d d = s.b - s.a;
    const double t = std::clamp((p - s.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (s.a + t * d - p).norm());
  }
  return best;
}

class Decimation : public ::testing::TestWithParam<DecimationMethod> {};

// Checks every structural guarantee of Decimate on `out` decimated from `in`.
void ExpectGuarantees(const TriangleMesh& in, const TriangleMesh& out, double eps,
                      const DecimationResult& r) {
  ASSERT_TRUE(out.Validate().ok());
  EXPECT_EQ(r.output_faces, static_cast<int64_t>(out.faces.size()));
  EXPECT_EQ(out.face_source.size(), out.faces.size());
  // face_source follows the faces: the inputs carry their face index, so the output's sources are
  // distinct input faces, each within the normal limit (45°) of the face it became.
  if (in.face_source.size() == in.faces.size() && out.face_source.size() == out.faces.size()) {
    std::set<int32_t> seen;
    for (size_t f = 0; f < out.faces.size(); ++f) {
      const int32_t s = out.face_source[f];
      ASSERT_GE(s, 0);
      ASSERT_LT(static_cast<size_t>(s), in.faces.size());
      EXPECT_TRUE(seen.insert(s).second) << "source " << s << " twice";
      EXPECT_GT(out.FaceNormal(f).dot(in.FaceNormal(static_cast<size_t>(s))),
                std::cos(DegToRad(45.0)) - 1e-9)
          << "face " << f << " from input face " << s;
    }
  }
  EXPECT_LE(r.max_vertex_error_m, eps);
  // No non-manifold edge, no face used twice.
  for (const auto& a : FaceAdjacency(out)) {
    for (int32_t x : a) EXPECT_NE(x, kNonManifold);
  }
  // Height fields with slopes under 45°: every face still faces up (no flip, normals stay within
  // max_normal_change_rad = 45° of the input faces they descend from), none degenerate.
  for (size_t f = 0; f < out.faces.size(); ++f) {
    EXPECT_GT(out.FaceNormal(f).z(), 0.0)
        << "face " << f << ": " << out.faces[f][0] << " " << out.faces[f][1] << " "
        << out.faces[f][2] << " area " << out.FaceArea(f);
  }
  // The bound: every input vertex within eps of the output surface.
  auto dist = SurfaceDistance::Build(out);
  ASSERT_TRUE(dist.ok());
  double worst = 0.0;
  for (const auto& v : in.vertices) worst = std::max(worst, dist->Distance(v));
  EXPECT_LE(worst, eps + 1e-12);
  // No boundary erosion: every input boundary vertex within eps of the output boundary.
  const auto out_b = BoundarySegments(out);
  const auto in_b = BoundarySegments(in);
  double worst_b = 0.0;
  for (const Segment& s : in_b) worst_b = std::max(worst_b, DistanceToSegments(s.a, out_b));
  EXPECT_LE(worst_b, eps + 1e-12);
}

TEST_P(Decimation, FlatPlaneCollapsesToFewTrianglesWithItsBoundary) {
  TriangleMesh in = GridMesh(41, 0.1, [](double x, double y) { return 0.1 * x - 0.05 * y; });
  TriangleMesh out = in;
  DecimationConfig cfg;
  cfg.max_error_m = 0.001;
  auto r = Decimate(out, cfg, GetParam());
  ASSERT_TRUE(r.ok());
  ExpectGuarantees(in, out, cfg.max_error_m, *r);
  EXPECT_LT(out.faces.size(), in.faces.size() / 20) << out.faces.size();
  // The square's four corners survive (boundary corners).
  for (const Eigen::Vector3d& c :
       {in.vertices[0], in.vertices[40], in.vertices[40 * 41], in.vertices[41 * 41 - 1]}) {
    bool found = false;
    // The paper's method keeps input vertices; the quadric one may re-solve a corner's position
    // (to rounding: two boundary planes meet there).
    for (const auto& v : out.vertices) found |= (v - c).norm() <= 1e-9;
    EXPECT_TRUE(found);
  }
}

TEST_P(Decimation, ErrorBoundHoldsOnBumpyNoisyTerrain) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.003);
  TriangleMesh in = GridMesh(81, 0.05, [&](double x, double y) {
    return 0.2 * std::sin(2.0 * x) * std::cos(1.5 * y) +
           0.15 * std::exp(-((x - 2) * (x - 2) + (y - 2) * (y - 2)) / 0.1) + noise(rng);
  });
  for (double eps : {0.005, 0.02}) {
    TriangleMesh out = in;
    DecimationConfig cfg;
    cfg.max_error_m = eps;
    auto r = Decimate(out, cfg, GetParam());
    ASSERT_TRUE(r.ok());
    ExpectGuarantees(in, out, eps, *r);
    EXPECT_LT(out.faces.size(), in.faces.size() / 2) << "eps " << eps;
    EXPECT_GT(r->removed_vertices, 0);
    EXPECT_EQ(r->input_faces, static_cast<int64_t>(in.faces.size()));
  }
}

TEST_P(Decimation, FeatureEdgesAreKeptWhenAsked) {
  // A shallow pyramid, slopes of 15° (adjacent faces' normals 21° apart, above a 20° feature
  // angle), with a bound (3 cm) above what removing the apex costs (< 2.7 cm): the apex is a
  // corner of four feature edges and must stay; the ridges must stay within the bound.
  const double top = std::tan(DegToRad(15.0));
  auto pyramid = [&](double x, double y) {
    return top * (1.0 - std::max(std::abs(x - 1.0), std::abs(y - 1.0)));
  };
  TriangleMesh in = GridMesh(21, 0.1, pyramid);
  DecimationConfig cfg;
  cfg.max_error_m = 0.03;
  cfg.feature_angle_rad = DegToRad(20.0);
  TriangleMesh kept = in, cut = in;
  auto rk = Decimate(kept, cfg, GetParam());
  cfg.preserve_features = false;
  auto rc = Decimate(cut, cfg, GetParam());
  ASSERT_TRUE(rk.ok() && rc.ok());
  ExpectGuarantees(in, kept, 0.03, *rk);
  ExpectGuarantees(in, cut, 0.03, *rc);
  auto dk = SurfaceDistance::Build(kept);
  auto dc = SurfaceDistance::Build(cut);
  ASSERT_TRUE(dk.ok() && dc.ok());
  // The ridges (the pyramid's feature edges) stay edge chains of the mesh with the criterion.
  // (Without it they happen to survive here too: the error bound and the normal limit protect
  // them; the criterion is what guarantees it.)
  double ridge_kept = 0.0, ridge_cut = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;  // from a base corner (t = 0) to the apex (t = 1)
    // The two ridges along the grid's diagonals (i, j) -> (i+1, j+1) are edge chains of the
    // input; the other two cross its faces.
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 2)}) {
      const Eigen::Vector2d xy = c + t * (Eigen::Vector2d(1, 1) - c);
      const Eigen::Vector3d p(xy.x(), xy.y(), pyramid(xy.x(), xy.y()));
      ridge_kept = std::max(ridge_kept, dk->Distance(p));
      ridge_cut = std::max(ridge_cut, dc->Distance(p));
    }
  }
  EXPECT_LT(ridge_kept, 1e-9);
  EXPECT_LE(ridge_cut, cfg.max_error_m);
  EXPECT_GE(kept.faces.size(), 4u);
}

TEST_P(Decimation, TargetFaceCountStopsEarly) {
  TriangleMesh in = GridMesh(41, 0.1, [](double, double) { return 0.0; });
  TriangleMesh out = in;
  DecimationConfig cfg;
  cfg.max_error_m = 0.01;
  cfg.target_faces = 1500;
  auto r = Decimate(out, cfg, GetParam());
  ASSERT_TRUE(r.ok());
  EXPECT_LE(out.faces.size(), 1500u);
  EXPECT_GT(out.faces.size(), 1400u);
}

// Degenerate sizes: no faces, one triangle, a flat 3 x 3 grid decimate with every guarantee; the
// triangle stays and the grid keeps at least the two triangles of its corners.
TEST_P(Decimation, TinyMeshesKeepTheirGuarantees) {
  TriangleMesh empty;
  auto r0 = Decimate(empty, DecimationConfig{}, GetParam());
  ASSERT_TRUE(r0.ok());
  EXPECT_EQ(r0->output_faces, 0);
  for (int n : {2, 3}) {
    TriangleMesh in = GridMesh(n, 1.0, [](double, double) { return 0.0; });
    if (n == 2) {
      in.faces.pop_back();
      in.face_source.pop_back();
      RemoveUnreferencedVertices(in);
    }
    TriangleMesh out = in;
    DecimationConfig cfg;
    cfg.max_error_m = 0.01;
    auto r = Decimate(out, cfg, GetParam());
    ASSERT_TRUE(r.ok());
    ExpectGuarantees(in, out, cfg.max_error_m, *r);
    EXPECT_GE(out.faces.size(), n == 2 ? 1u : 2u);
  }
}

TEST_P(Decimation, BadConfigIsNamed) {
  TriangleMesh m = GridMesh(5, 0.1, [](double, double) { return 0.0; });
  DecimationConfig cfg;
  cfg.max_error_m = 0.0;
  auto r = Decimate(m, cfg, GetParam());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_error_m"), std::string::npos);
  cfg = {};
  cfg.max_normal_change_rad = 2.0;
  r = Decimate(m, cfg, GetParam());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_normal_change_rad"), std::string::npos);
  cfg = {};
  cfg.boundary_weight = -1.0;
  r = Decimate(m, cfg, GetParam());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("boundary_weight"), std::string::npos);
  m.faces[0][1] = 99;
  r = Decimate(m, DecimationConfig{}, GetParam());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("face 0"), std::string::npos);
}

// The quadric decimator places merged vertices off the input (GH97's optimal placement): on a
// curved surface some output vertices are new, and at the same budget its error against the
// input is smaller than the paper's method's, which keeps input vertices.
TEST(QuadricDecimation, MovesVerticesAndBeatsVertexRemovalAtTheSameBudget) {
  TriangleMesh in = GridMesh(61, 0.05, [](double x, double y) {
    return 0.3 * std::sin(1.7 * x) * std::cos(1.3 * y) + 0.05 * x * y;
  });
  DecimationConfig cfg;
  cfg.max_error_m = 0.02;
  cfg.target_faces = static_cast<int64_t>(in.faces.size() / 5);
  TriangleMesh quadric = in, paper = in;
  auto rq = DecimateQuadric(quadric, cfg);
  auto rp = Decimate(paper, cfg);
  ASSERT_TRUE(rq.ok() && rp.ok());
  ExpectGuarantees(in, quadric, cfg.max_error_m, *rq);
  EXPECT_LE(quadric.faces.size(), static_cast<size_t>(cfg.target_faces));
  size_t moved = 0;
  std::set<std::array<double, 3>> inputs;
  for (const auto& v : in.vertices) inputs.insert({v.x(), v.y(), v.z()});
  for (const auto& v : quadric.vertices) moved += inputs.count({v.x(), v.y(), v.z()}) == 0;
  EXPECT_GT(moved, quadric.vertices.size() / 4);
  auto full = SurfaceDistance::Build(in);
  ASSERT_TRUE(full.ok());
  const SurfaceErrorStats eq = SampledSurfaceError(quadric, *full, 3);
  const SurfaceErrorStats ep = SampledSurfaceError(paper, *full, 3);
  RecordProperty("quadric_rms_mm", std::to_string(1e3 * eq.rms_m));
  RecordProperty("schroeder_rms_mm", std::to_string(1e3 * ep.rms_m));
  EXPECT_LT(eq.rms_m, ep.rms_m);
}

// Two boundary fans meeting at a vertex (a bowtie, as shadow removal leaves) and a
// non-manifold edge: the vertices there are left alone, the rest decimates.
TEST(QuadricDecimation, NonManifoldVerticesAreLeftAlone) {
  TriangleMesh in = GridMesh(21, 0.1, [](double, double) { return 0.0; });
  // Cut the grid's faces in the quadrants x > 1, y < 1 and x < 1, y > 1 near the centre so that
  // the two remaining quadrants touch only at the centre vertex (index 10 * 21 + 10).
  TriangleMesh cut;
  cut.vertices = in.vertices;
  const Eigen::Vector3d centre = in.vertices[10 * 21 + 10];
  for (size_t f = 0; f < in.faces.size(); ++f) {
    const Eigen::Vector3d c = in.FaceCentroid(f) - centre;
    if ((c.x() > 0) != (c.y() > 0)) continue;
    cut.faces.push_back(in.faces[f]);
    cut.face_source.push_back(static_cast<int32_t>(cut.faces.size() - 1));
  }
  RemoveUnreferencedVertices(cut);
  TriangleMesh out = cut;
  DecimationConfig cfg;
  cfg.max_error_m = 0.001;
  auto r = DecimateQuadric(out, cfg);
  ASSERT_TRUE(r.ok());
  ExpectGuarantees(cut, out, cfg.max_error_m, *r);
  EXPECT_LT(out.faces.size(), cut.faces.size() / 10);
  bool centre_kept = false;
  for (const auto& v : out.vertices) centre_kept |= (v - centre).norm() == 0.0;
  EXPECT_TRUE(centre_kept);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, Decimation,
                         ::testing::Values(DecimationMethod::kSchroeder,
                                           DecimationMethod::kQuadric),
                         [](const ::testing::TestParamInfo<DecimationMethod>& param) {
                           return std::string(DecimationMethodName(param.param));
                         });

TEST(DecimationMethod, NamesRoundTripAndABadNameIsNamed) {
  for (DecimationMethod m : {DecimationMethod::kSchroeder, DecimationMethod::kQuadric}) {
    auto p = ParseDecimationMethod(DecimationMethodName(m));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(*p, m);
  }
  auto bad = ParseDecimationMethod("meshopt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("meshopt"), std::string::npos);
}

}  // namespace
}  // namespace terramesh::terrain
