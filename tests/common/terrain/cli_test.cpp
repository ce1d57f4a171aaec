// `ground_app mesh build` and `ground_app reproduce terrain` as scripts use them: exit codes,
// the --json result, the files they write (docs/terrain.md §Reproduce).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/mesh_io.hpp"
#include "common/io/scan_io.hpp"
#include "tests/common/terrain/synthetic_scan.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::terrain {
namespace {

using nlohmann::json;

std::string GroundApp() { return (terramesh::test::BinDir() / "ground_app").string(); }

// The last stdout line: the result object (earlier lines are progress events).
json LastJson(const std::string& out) {
  std::istringstream lines(out);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (!line.empty()) last = line;
  }
  return json::parse(last, nullptr, /*allow_exceptions=*/false);
}

bool IsPng(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  return f && sig[1] == 'P' && sig[2] == 'N' && sig[3] == 'G';
}

TEST(TerrainCli, MeshBuildWritesTheMeshThePictureAndTheFigures) {
  const auto dir = terramesh::test::TempDir("terrain_cli");
  const Scan scan = test::MakeSyntheticScan(test::MakeRockyTerrain(30, 4), {});
  ASSERT_TRUE(io::WriteScan(dir / "scan.ply", scan).ok());
  auto r =
      terramesh::test::Run({GroundApp(), "mesh", "build", "--scan", (dir / "scan.ply").string(),
                            "--out", (dir / "mesh.ply").string(), "--png",
                            (dir / "mesh.png").string(), "--decimate-error", "0.01", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = LastJson(r.out);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j["points"].get<int64_t>(), static_cast<int64_t>(scan.size()));
  EXPECT_EQ(j["delaunay_triangles"].get<int64_t>(),
            j["removed_cv"].get<int64_t>() + j["removed_perimeter"].get<int64_t>() +
                j["removed_discontinuity"].get<int64_t>() + j["filtered_triangles"].get<int64_t>());
  EXPECT_LT(j["decimated_triangles"].get<int64_t>(), j["filtered_triangles"].get<int64_t>());
  EXPECT_LE(j["error"]["max_input_vertex_error_m"].get<double>(), 0.01);
  EXPECT_NEAR(j["cv_threshold_percent"].get<double>(), 8.0, 1e-9);
  EXPECT_FALSE(j["raster_filter"].get<bool>());  // the default: the paper's two filters
  EXPECT_EQ(j["removed_discontinuity"].get<int64_t>(), 0);
  for (const char* stage : {"delaunay", "shadow_filter", "decimation", "total"}) {
    EXPECT_GE(j["times_s"][stage].get<double>(), 0.0) << stage;
  }
  auto mesh = io::ReadMesh(dir / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(static_cast<int64_t>(mesh->faces.size()), j["decimated_triangles"].get<int64_t>());
  EXPECT_TRUE(IsPng(dir / "mesh.png"));

  // The caller's thresholds are used and reported.
  r = terramesh::test::Run({GroundApp(), "mesh", "build", "--scan", (dir / "scan.ply").string(),
                            "--out", (dir / "mesh2.ply").string(), "--cv", "3", "--max-perimeter",
                            "1.5", "--no-decimate", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json k = LastJson(r.out);
  EXPECT_EQ(k["cv_threshold_percent"].get<double>(), 3.0);
  EXPECT_EQ(k["max_perimeter_m"].get<double>(), 1.5);
  EXPECT_GT(k["removed_cv"].get<int64_t>(), j["removed_cv"].get<int64_t>());
  EXPECT_EQ(k["decimated_triangles"].get<int64_t>(), k["filtered_triangles"].get<int64_t>());

  // --raster-filter adds the raster discontinuity test after the paper's filters (which remove
  // the same faces as without it).
  r = terramesh::test::Run({GroundApp(), "mesh", "build", "--scan", (dir / "scan.ply").string(),
                            "--out", (dir / "mesh3.ply").string(), "--raster-filter",
                            "--no-decimate", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = LastJson(r.out);
  EXPECT_TRUE(m["raster_filter"].get<bool>());
  EXPECT_GT(m["removed_discontinuity"].get<int64_t>(), 0);
  EXPECT_EQ(m["removed_cv"].get<int64_t>(), j["removed_cv"].get<int64_t>());
  EXPECT_EQ(m["removed_perimeter"].get<int64_t>(), j["removed_perimeter"].get<int64_t>());
  EXPECT_EQ(m["filtered_triangles"].get<int64_t>(),
            j["filtered_triangles"].get<int64_t>() - m["removed_discontinuity"].get<int64_t>());
}

TEST(TerrainCli, BadInputExitsWith2AndNamesIt) {
  const auto dir = terramesh::test::TempDir("terrain_cli_bad");
  auto r =
      terramesh::test::Run({GroundApp(), "mesh", "build", "--scan", (dir / "missing.ply").string(),
                            "--out", (dir / "m.ply").string(), "--json"});
  EXPECT_EQ(r.exit_code, 2);
  const json j = LastJson(r.out);
  ASSERT_TRUE(j.contains("error")) << r.out;
  EXPECT_NE(j["error"]["message"].get<std::string>().find("missing.ply"), std::string::npos);
  {
    std::ofstream f(dir / "junk.ply");
    f << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n";
  }
  r = terramesh::test::Run({GroundApp(), "mesh", "build", "--scan", (dir / "junk.ply").string(),
                            "--out", (dir / "m.ply").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = terramesh::test::Run({GroundApp(), "mesh", "build", "--scan", (dir / "junk.ply").string(),
                            "--out", (dir / "m.ply").string(), "--method", "nope"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(TerrainCli, ReproduceTerrainPrintsThePapersFiguresBesideOurs) {
  const auto dir = terramesh::test::TempDir("terrain_reproduce");
  // A coarser step than the default keeps the test quick; the command is the same.
  auto r = terramesh::test::Run(
      {GroundApp(), "reproduce", "terrain", "--out", dir.string(), "--step", "0.3", "--json"},
      300.0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = LastJson(r.out);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j["paper"]["points"].get<int64_t>(), 49468);
  EXPECT_EQ(j["paper"]["filtered_triangles"].get<int64_t>(), 97623);
  EXPECT_GT(j["ours"]["points"].get<int64_t>(), 10000);
  // The paper's filters and the default, each against both truths, scored on the same faces.
  ASSERT_EQ(j["shadow_scores"].size(), 4u);
  for (const auto& sc : j["shadow_scores"]) {
    EXPECT_GT(sc["true_positive"].get<int64_t>(), 0) << sc.dump();
    EXPECT_EQ(
        sc["true_positive"].get<int64_t>() + sc["false_negative"].get<int64_t>(),
        j["shadow_scores"][sc["truth"] == j["shadow_scores"][0]["truth"] ? 0 : 2]["true_positive"]
                .get<int64_t>() +
            j["shadow_scores"][sc["truth"] == j["shadow_scores"][0]["truth"] ? 0 : 2]
             ["false_negative"]
                 .get<int64_t>())
        << "one truth, one count of true shadows: " << sc.dump();
  }
  EXPECT_EQ(j["ours"]["delaunay_triangles"].get<int64_t>(),
            j["ours"]["removed_cv"].get<int64_t>() + j["ours"]["removed_perimeter"].get<int64_t>() +
                j["ours"]["removed_discontinuity"].get<int64_t>() +
                j["ours"]["filtered_triangles"].get<int64_t>());
  EXPECT_TRUE(IsPng(dir / "terrain_fig5_mesh.png"));
  EXPECT_TRUE(IsPng(dir / "terrain_fig6_decimated.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "terrain_results.md"));
}

}  // namespace
}  // namespace terramesh::terrain
