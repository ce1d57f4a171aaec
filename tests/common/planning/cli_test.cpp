// `ground_app plan` as scripts use it: the --json result, the picture, exit codes for bad input,
// the cost registry, and a plan across the real ERC MarsYard heightmap that keeps off its slopes
// steeper than the limit.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/mesh_io.hpp"
#include "tests/common/planning/test_meshes.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::planning {
namespace {

using nlohmann::json;

std::string GroundApp() { return (terramesh::test::BinDir() / "ground_app").string(); }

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

// 60 m x 40 m of flat ground with a 2 m wall across x = 30 m, open for y > 30 m.
std::filesystem::path WallMesh(const std::filesystem::path& dir) {
  const TriangleMesh m = test::GridMesh(61, 41, 1.0, [](double x, double y) {
    return (x > 29.5 && x < 30.5 && y < 30.0) ? 2.0 : 0.0;
  });
  const auto path = dir / "wall.ply";
  EXPECT_TRUE(io::WriteMesh(path, m).ok());
  return path;
}

TEST(PlanCli, PlansRoundTheWallWithSegmentsJsonAndPicture) {
  const auto dir = terramesh::test::TempDir("plan_cli");
  const auto mesh = WallMesh(dir);
  auto r = terramesh::test::Run({GroundApp(), "plan", "--mesh", mesh.string(), "--from", "5,5",
                                 "--to", "55,5", "--cost", "distance", "--png",
                                 (dir / "plan.png").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = LastJson(r.out);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  // Round the end of the wall at y = 30: longer than twice the way up to it.
  const double length = j["length_m"].get<double>();
  EXPECT_GT(length, 2.0 * std::hypot(25.0, 25.0));
  EXPECT_LE(length, j["raw_length_m"].get<double>());
  EXPECT_GT(j["raw_waypoints"].size(), j["waypoints"].size());
  double seg_sum = 0.0;
  for (const auto& s : j["segments"]) {
    seg_sum += s["length_m"].get<double>();
    EXPECT_LE(s["length_m"].get<double>(), 30.0 + 1e-9);
    EXPECT_TRUE(s["end_pose"].contains("yaw_deg"));
  }
  EXPECT_NEAR(seg_sum, length, 1e-6);
  EXPECT_GE(j["segments"].size(), 3u);
  EXPECT_GT(j["nodes_expanded"].get<int64_t>(), 0);
  // The default search grows from both ends.
  EXPECT_EQ(j["algorithm"], "astar_bidir");
  EXPECT_EQ(j["direction"], "both");
  for (const char* t : {"locate", "search", "simplify", "segment", "plan_total", "graph_build"}) {
    EXPECT_GE(j["timings_ms"][t].get<double>(), 0.0) << t;
  }
  EXPECT_TRUE(IsPng(dir / "plan.png"));
  // The goal beyond the wall's open end is reached without crossing the wall.
  for (const auto& p : j["waypoints"]) {
    EXPECT_LT(p[2].get<double>(), 0.5);
  }
}

TEST(PlanCli, BadInputIsExitCodeTwoWithTheReason) {
  const auto dir = terramesh::test::TempDir("plan_cli_bad");
  const auto mesh = WallMesh(dir);
  auto cost = terramesh::test::Run({GroundApp(), "plan", "--mesh", mesh.string(), "--from", "5,5",
                                    "--to", "55,5", "--cost", "fastest", "--json"});
  EXPECT_EQ(cost.exit_code, 2);
  const json e = LastJson(cost.out);
  ASSERT_FALSE(e.is_discarded()) << cost.out;
  EXPECT_NE(e["error"]["message"].get<std::string>().find("available: distance"),
            std::string::npos);
  auto off = terramesh::test::Run(
      {GroundApp(), "plan", "--mesh", mesh.string(), "--from", "5,5", "--to", "95,5"});
  EXPECT_EQ(off.exit_code, 2);
  EXPECT_NE(off.err.find("off the mesh"), std::string::npos) << off.err;
  auto wall = terramesh::test::Run(
      {GroundApp(), "plan", "--mesh", mesh.string(), "--from", "5,5", "--to", "30,5"});
  EXPECT_EQ(wall.exit_code, 2);
  EXPECT_NE(wall.err.find("impassable"), std::string::npos) << wall.err;
  auto both = terramesh::test::Run({GroundApp(), "plan", "--from", "5,5", "--to", "6,6"});
  EXPECT_EQ(both.exit_code, 2);
  auto missing = terramesh::test::Run(
      {GroundApp(), "plan", "--mesh", (dir / "none.ply").string(), "--from", "5,5", "--to", "6,6"});
  EXPECT_EQ(missing.exit_code, 2);
  auto point = terramesh::test::Run(
      {GroundApp(), "plan", "--mesh", mesh.string(), "--from", "5,abc", "--to", "6,6"});
  EXPECT_EQ(point.exit_code, 2);
  auto direction = terramesh::test::Run({GroundApp(), "plan", "--mesh", mesh.string(), "--from",
                                         "5,5", "--to", "55,5", "--direction", "sideways"});
  EXPECT_EQ(direction.exit_code, 2);
  EXPECT_NE(direction.err.find("available: auto, forward, reverse"), std::string::npos)
      << direction.err;
}

TEST(PlanCli, EitherSearchDirectionGivesTheSameCost) {
  const auto dir = terramesh::test::TempDir("plan_cli_direction");
  const auto mesh = WallMesh(dir);
  double cost[2] = {0, 0};
  int k = 0;
  for (const char* d : {"forward", "reverse"}) {
    auto r = terramesh::test::Run({GroundApp(), "plan", "--mesh", mesh.string(), "--from", "5,5",
                                   "--to", "55,5", "--cost", "distance", "--algorithm", "astar",
                                   "--direction", d, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = LastJson(r.out);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    EXPECT_EQ(j["direction"], d);
    // The path still runs from the start to the goal.
    EXPECT_NEAR(j["waypoints"].front()[0].get<double>(), 5.0, 1.0);
    EXPECT_NEAR(j["waypoints"].back()[0].get<double>(), 55.0, 1.0);
    cost[k++] = j["cost"].get<double>();
  }
  EXPECT_NEAR(cost[0], cost[1], 1e-9 * cost[0]);
}

TEST(PlanCli, ListsTheCostFunctions) {
  auto r = terramesh::test::Run({GroundApp(), "plan", "--list-costs", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = LastJson(r.out);
  ASSERT_EQ(j["cost_functions"].size(), 7u);
  EXPECT_EQ(j["cost_functions"][5]["name"], "distance_slope");
  EXPECT_EQ(j["cost_functions"][5]["parameters"][0]["name"], "slope_weight");
}

TEST(PlanCli, MarsYardPlanKeepsOffSlopesSteeperThanTheLimit) {
  TM_REQUIRE_DATA("terrain/erc_marsyard/marsyard2022_terrain_hm.tif");
  const auto dem = terramesh::test::DataDir() / "terrain/erc_marsyard/marsyard2022_terrain_hm.tif";
  auto r = terramesh::test::Run({GroundApp(), "plan", "--dem", dem.string(), "--from", "-21,-21",
                                 "--to", "21,21", "--cost", "distance_slope", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = LastJson(r.out);
  EXPECT_EQ(j["mesh"]["faces"].get<int64_t>(), 2 * 256 * 256);
  EXPECT_LE(j["max_slope_deg"].get<double>(), 25.0);
  for (const auto& s : j["segments"]) EXPECT_LE(s["max_slope_deg"].get<double>(), 25.0);
  // The yard's slopes force a detour: longer than the straight line.
  EXPECT_GT(j["length_m"].get<double>(), std::hypot(42.0, 42.0) * 1.05);
}

TEST(PlanCli, OlindaDemAsAnRtinInUtmMetres) {
  TM_REQUIRE_DATA("terrain/olinda_srtm_dem/olinda_dem_utm25s.tif");
  const auto dem = terramesh::test::DataDir() / "terrain/olinda_srtm_dem/olinda_dem_utm25s.tif";
  auto r = terramesh::test::Run({GroundApp(), "plan", "--dem", dem.string(), "--from",
                                 "289400,9111400", "--to", "298000,9120000", "--dem-mode", "rtin",
                                 "--dem-error", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = LastJson(r.out);
  // 111 x 111 samples at 90 m: fewer RTIN faces than the 2 x 110 x 110 of the full grid.
  EXPECT_LT(j["mesh"]["faces"].get<int64_t>(), 2 * 110 * 110);
  const double straight = std::hypot(8600.0, 8600.0);
  EXPECT_GE(j["length_m"].get<double>(), straight);
  EXPECT_LT(j["length_m"].get<double>(), 1.2 * straight);
  EXPECT_LE(j["max_slope_deg"].get<double>(), 25.0);
  // 20-30 m segments over 12 km.
  EXPECT_GE(j["segments"].size(), static_cast<size_t>(straight / 30.0));
  EXPECT_NEAR(j["segments"][0]["end_pose"]["x_m"].get<double>(), 289400.0, 30.0);
}

}  // namespace
}  // namespace terramesh::planning
