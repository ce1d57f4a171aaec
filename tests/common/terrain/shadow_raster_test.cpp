// The raster discontinuity filter and the interior ground truth (docs/terrain.md §Shadow
// filtering) on an analytic scene with known answers: a scanner 1.5 m above a ground plane,
// optionally a floating plate 0.1 m above the ground that hides the ground behind and below it.
// Every return knows which surface it hit, so the faces spanning the two surfaces are the known
// shadows, and a ray caster gives the exact true range.
#include <cmath>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "common/core/pose.hpp"
#include "common/core/spherical.hpp"
#include "common/terrain/delaunay.hpp"
#include "common/terrain/shadow_filter.hpp"
#include "common/terrain/shadow_truth.hpp"

namespace terramesh::terrain {
namespace {

constexpr double kHeightM = 1.5;

struct Scene {
  bool plate = false;
  double plate_x0 = 4.0, plate_x1 = 5.0, plate_half_width = 0.6, plate_height = 0.1;

  // Range along a unit ray from the origin (the scanner, 1.5 m above the ground z = -1.5); which
  // surface it hit (0 ground, 1 plate).
  std::optional<std::pair<double, int>> Cast(const Eigen::Vector3d& d) const {
    if (d.z() >= 0.0) return std::nullopt;
    if (plate) {
      const double t = (kHeightM - plate_height) / -d.z();
      const Eigen::Vector3d q = t * d;
      if (q.x() >= plate_x0 && q.x() <= plate_x1 && std::abs(q.y()) <= plate_half_width) {
        return std::pair{t, 1};
      }
    }
    const double t = kHeightM / -d.z();
    if (t > 60.0) return std::nullopt;
    return std::pair{t, 0};
  }
};

struct SceneScan {
  Scan scan;
  std::vector<int> surface;  // per point
};

// Exact raster: elevation -40°..-2° (grazing angles 2°..40° on the ground), azimuth ±10°.
SceneScan ScanScene(const Scene& scene, double step_deg, double noise_sigma_m, uint64_t seed) {
  SceneScan out;
  Scan& s = out.scan;
  const double step = DegToRad(step_deg);
  s.grid.azimuth_step_rad = s.grid.elevation_step_rad = step;
  s.grid.azimuth_min_rad = DegToRad(-10.0);
  s.grid.elevation_min_rad = DegToRad(-40.0);
  s.grid.cols = static_cast<int32_t>(std::lround(DegToRad(20.0) / step)) + 1;
  s.grid.rows = static_cast<int32_t>(std::lround(DegToRad(38.0) / step)) + 1;
  s.T_map_scanner_true = Pose3::Identity();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma_m);
  for (int32_t r = 0; r < s.grid.rows; ++r) {
    for (int32_t c = 0; c < s.grid.cols; ++c) {
      const double az = s.grid.AzimuthOf(c), el = s.grid.ElevationOf(r);
      const auto hit = scene.Cast(DirectionFromAngles(az, el));
      if (!hit) continue;
      const double range = hit->first + (noise_sigma_m > 0.0 ? noise(rng) : 0.0);
      s.points_scanner.push_back(FromSpherical({az, el, range}));
      s.row.push_back(r);
      s.col.push_back(c);
      out.surface.push_back(hit->second);
    }
  }
  return out;
}

std::vector<double> Ranges(const Scan& s) {
  std::vector<double> r(s.size());
  for (size_t i = 0; i < s.size(); ++i) r[i] = s.points_scanner[i].norm();
  return r;
}

RangeCaster CasterFor(const Scene& scene) {
  return [scene](const Eigen::Vector3d&, const Eigen::Vector3d& d) -> std::optional<double> {
    const auto hit = scene.Cast(d);
    return hit ? std::optional<double>(hit->first) : std::nullopt;
  };
}

std::vector<uint8_t> RasterFlags(const Scan& scan, const std::vector<Face>& faces) {
  const auto disc = RasterDiscontinuities(Ranges(scan), scan.row, scan.col, scan.grid, {});
  std::vector<uint8_t> out(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    out[f] = FaceCrossesDiscontinuity(disc, scan.row, scan.col, faces[f]) ? 1 : 0;
  }
  return out;
}

TEST(RasterShadow, AnObliquePlaneHasNoDiscontinuityAtEitherStep) {
  for (double step : {0.26, 0.16}) {
    const SceneScan ss = ScanScene({}, step, 0.0, 1);
    const auto tri = TriangulateScan(ss.scan).value();
    const auto disc =
        RasterDiscontinuities(Ranges(ss.scan), ss.scan.row, ss.scan.col, ss.scan.grid, {});
    int64_t bits = 0;
    for (uint8_t b : disc) bits += b != 0;
    EXPECT_EQ(bits, 0) << "step " << step;
    // The far rows (grazing 2°) have range steps of 13 % (0.26°): CV removes them, the raster
    // test does not.
    const auto flags = RasterFlags(ss.scan, tri.faces);
    int64_t removed = 0;
    for (uint8_t x : flags) removed += x;
    EXPECT_EQ(removed, 0) << "step " << step;
    // The interior truth: a plane is on the surface everywhere, however oblique.
    const auto truth = TrueShadowFacesInterior(ss.scan, tri.faces, CasterFor({}));
    int64_t shadows = 0;
    for (uint8_t x : truth) shadows += x;
    EXPECT_EQ(shadows, 0) << "step " << step;
  }
}

TEST(RasterShadow, RangeNoiseRarelyLooksLikeADiscontinuity) {
  // 5 mm noise (the ILRIS-3D's): tau = 4 sigma sqrt 6 keeps false discontinuities rare, and the
  // truth's 5 sigma tolerance keeps the plane a plane.
  const SceneScan ss = ScanScene({}, 0.26, 0.005, 7);
  const auto tri = TriangulateScan(ss.scan).value();
  const auto flags = RasterFlags(ss.scan, tri.faces);
  int64_t removed = 0;
  for (uint8_t x : flags) removed += x;
  EXPECT_LE(removed, static_cast<int64_t>(tri.faces.size()) / 1000) << tri.faces.size();
  const auto truth = TrueShadowFacesInterior(ss.scan, tri.faces, CasterFor({}));
  int64_t shadows = 0;
  for (uint8_t x : truth) shadows += x;
  EXPECT_EQ(shadows, 0);
}

TEST(RasterShadow, FacesSpanningThePlateAndTheGroundAreTheShadows) {
  Scene scene;
  scene.plate = true;
  for (double step : {0.26, 0.16}) {
    const SceneScan ss = ScanScene(scene, step, 0.0, 1);
    const auto tri = TriangulateScan(ss.scan).value();
    std::vector<uint8_t> mixed(tri.faces.size());
    int64_t n_mixed = 0;
    for (size_t f = 0; f < tri.faces.size(); ++f) {
      const Face& t = tri.faces[f];
      const int s0 = ss.surface[static_cast<size_t>(t[0])];
      mixed[f] = s0 != ss.surface[static_cast<size_t>(t[1])] ||
                 s0 != ss.surface[static_cast<size_t>(t[2])];
      n_mixed += mixed[f];
    }
    ASSERT_GT(n_mixed, 100) << "step " << step;
    // The raster test finds exactly the faces that span the two surfaces.
    const auto flags = RasterFlags(ss.scan, tri.faces);
    const ShadowScore raster = ScoreShadows(mixed, flags);
    EXPECT_EQ(raster.false_negative, 0) << "step " << step;
    EXPECT_EQ(raster.false_positive, 0) << "step " << step;
    // The interior truth: every spanning face leaves the surface; so do the few ground faces
    // whose interior the plate's corner pokes into (some of their sample rays hit the plate),
    // which no test on the vertices can see.
    const auto truth = TrueShadowFacesInterior(ss.scan, tri.faces, CasterFor(scene));
    const ShadowScore t = ScoreShadows(mixed, truth);
    EXPECT_EQ(t.false_negative, 0) << "step " << step;
    EXPECT_LE(t.false_positive, 4) << "step " << step;
    for (size_t f = 0; f < truth.size(); ++f) {
      if (!truth[f] || mixed[f]) continue;
      const auto& p = ss.scan.points_scanner;
      const Eigen::Vector3d& a = p[static_cast<size_t>(tri.faces[f][0])];
      const Eigen::Vector3d& b = p[static_cast<size_t>(tri.faces[f][1])];
      const Eigen::Vector3d& c = p[static_cast<size_t>(tri.faces[f][2])];
      int on_plate = 0;
      for (int i = 0; i <= 8; ++i) {
        for (int j = 0; i + j <= 8; ++j) {
          const auto hit = scene.Cast(((i * a + j * b + (8 - i - j) * c) / 8.0).normalized());
          on_plate += hit && hit->second == 1;
        }
      }
      EXPECT_GT(on_plate, 0) << "face " << f << " step " << step;
    }
    // The plate at 4-5 m is 0.1 m above the ground: gaps of 6-7 % of the range, CV <= 4 % for
    // a face with two vertices on one side. The paper's CV misses about half or more of them.
    std::vector<double> r = Ranges(ss.scan);
    ShadowThresholds th;
    th.cv_percent = DefaultCvThresholdPercent(DegToRad(step));
    const auto cv = ClassifyShadows(ss.scan.points_scanner, r, tri.faces, th);
    const ShadowScore c = ScoreShadows(mixed, cv);
    RecordProperty("cv_recall_step_" + std::to_string(step), std::to_string(c.recall));
    EXPECT_LT(c.recall, 0.6) << "step " << step;
  }
}

TEST(RasterShadow, AFaceThatSkipsARasterCellIsAShadow) {
  // Three points in cells (0, 0), (0, 2), (1, 1): the edge (0, 0)-(0, 2) skips (0, 1), where the
  // ray returned nothing.
  const std::vector<int32_t> row = {0, 0, 1}, col = {0, 2, 1};
  const std::vector<uint8_t> disc(3, 0);
  EXPECT_TRUE(FaceCrossesDiscontinuity(disc, row, col, {0, 1, 2}));
  const std::vector<int32_t> col2 = {0, 1, 1};
  const std::vector<int32_t> row2 = {0, 0, 1};
  EXPECT_FALSE(FaceCrossesDiscontinuity(disc, row2, col2, {0, 1, 2}));
}

TEST(RasterShadow, StepsJumpsKinksAndThinFeaturesAlongOneRow) {
  ScanGrid g;
  g.rows = 1;
  g.cols = 8;
  g.azimuth_step_rad = g.elevation_step_rad = DegToRad(0.26);
  std::vector<int32_t> row(8, 0), col = {0, 1, 2, 3, 4, 5, 6, 7};
  RasterShadowConfig cfg;
  auto bits = [&](const std::vector<double>& r) {
    const auto d = RasterDiscontinuities(r, row, col, g, cfg);
    std::vector<int> out;
    for (size_t i = 0; i + 1 < r.size(); ++i) out.push_back(d[i] & 1);
    return out;
  };
  // Evenly growing steps (a plane): continuous.
  EXPECT_EQ(bits({4.0, 4.05, 4.1, 4.16, 4.22, 4.29, 4.36, 4.44}),
            (std::vector<int>{0, 0, 0, 0, 0, 0, 0}));
  // A 0.2 m gap at 4 m (5 % of the range, CV 2.5 %): only the gap's edge.
  EXPECT_EQ(bits({4.0, 4.05, 4.1, 4.35, 4.4, 4.45, 4.5, 4.55}),
            (std::vector<int>{0, 0, 1, 0, 0, 0, 0}));
  // A kink (ground meets a wall facing the scanner): steps 0.05 then 0: continuous.
  EXPECT_EQ(bits({4.0, 4.05, 4.1, 4.15, 4.17, 4.17, 4.17, 4.17}),
            (std::vector<int>{0, 0, 0, 0, 0, 0, 0}));
  // A thin feature one cell wide in front: both of its edges.
  EXPECT_EQ(bits({4.0, 4.05, 4.1, 3.7, 4.2, 4.25, 4.3, 4.35}),
            (std::vector<int>{0, 0, 1, 1, 0, 0, 0}));
  // Noise below tau is not a discontinuity.
  EXPECT_EQ(bits({4.0, 4.06, 4.09, 4.16, 4.19, 4.26, 4.29, 4.36}),
            (std::vector<int>{0, 0, 0, 0, 0, 0, 0}));
}

TEST(RasterShadow, FusedFilterCountsMatchTheClassification) {
  Scene scene;
  scene.plate = true;
  const SceneScan ss = ScanScene(scene, 0.26, 0.005, 3);
  const auto tri = TriangulateScan(ss.scan).value();
  const auto r = Ranges(ss.scan);
  const auto disc = RasterDiscontinuities(r, ss.scan.row, ss.scan.col, ss.scan.grid, {});
  const ShadowThresholds th = ResolveShadowThresholds({}, ss.scan.grid, 60.0).value();
  std::vector<Face> kept, cv, per, dis;
  const ShadowFilterCounts c = FilterShadows(ss.scan.points_scanner, r, ss.scan.row, ss.scan.col,
                                             disc, tri.faces, th, kept, &cv, &per, &dis);
  const auto cls =
      ClassifyShadows(ss.scan.points_scanner, r, ss.scan.row, ss.scan.col, disc, tri.faces, th);
  int64_t n[4] = {0, 0, 0, 0};
  for (uint8_t x : cls) ++n[x];
  EXPECT_EQ(c.kept, n[0]);
  EXPECT_EQ(c.removed_cv, n[1]);
  EXPECT_EQ(c.removed_perimeter, n[2]);
  EXPECT_EQ(c.removed_discontinuity, n[3]);
  EXPECT_GT(c.removed_discontinuity, 0);
  EXPECT_EQ(static_cast<int64_t>(dis.size()), c.removed_discontinuity);
  EXPECT_EQ(c.input_faces, c.kept + c.removed_cv + c.removed_perimeter + c.removed_discontinuity);
  // The paper's filters alone remove the same CV and perimeter faces.
  std::vector<Face> kept_paper;
  const ShadowFilterCounts p = FilterShadows(ss.scan.points_scanner, r, tri.faces, th, kept_paper);
  EXPECT_EQ(p.removed_cv, c.removed_cv);
  EXPECT_EQ(p.removed_perimeter, c.removed_perimeter);
  EXPECT_EQ(p.kept, c.kept + c.removed_discontinuity);
}

TEST(RasterShadow, BadConfigIsNamed) {
  ShadowFilterConfig c;
  c.raster_discontinuity = true;
  c.raster.relative_step_change = -1.0;
  ScanGrid g;
  g.azimuth_step_rad = g.elevation_step_rad = DegToRad(0.26);
  auto t = ResolveShadowThresholds(c, g, 10.0);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("relative_step_change"), std::string::npos);
  c.raster_discontinuity = false;  // not used: not checked
  EXPECT_TRUE(ResolveShadowThresholds(c, g, 10.0).ok());
}

}  // namespace
}  // namespace terramesh::terrain
