// The ground_app binary as scripts use it: exit codes (0 ok, 1 failure, 2 bad usage or input),
// the JSON shapes of --json (NDJSON progress events, then one result object), against a real
// rover_server and real files (docs/operator-guide.md).
#include <signal.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/scan_io.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "db/archive.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

using nlohmann::json;

std::string GroundApp() { return (test::BinDir() / "ground_app").string(); }

// Every stdout line is one JSON object: progress events, then the result (returned).
json ParseNdjson(const std::string& out, int* progress_events) {
  std::istringstream lines(out);
  std::string line;
  json last;
  double previous = -1.0;
  *progress_events = 0;
  while (std::getline(lines, line)) {
    json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    EXPECT_FALSE(j.is_discarded()) << "not JSON: " << line;
    if (j.is_discarded()) continue;
    if (j.contains("progress")) {
      EXPECT_TRUE(j["stage"].is_string()) << line;
      const double f = j["progress"].get<double>();
      EXPECT_GE(f, 0.0);
      EXPECT_LE(f, 1.0);
      if (j["stage"] == "scanning") {
        EXPECT_GE(f, previous) << line;
        previous = f;
      }
      ++*progress_events;
    }
    last = j;
  }
  return last;
}

// With no subcommand ground_app opens the console (tests/ui drive it under Xvfb); with no display
// to open it on, that is a clear error, not a crash or a hang.
TEST(GroundAppCliTest, NoSubcommandWithoutADisplayIsAClearError) {
  ::unsetenv("DISPLAY");
  ::unsetenv("WAYLAND_DISPLAY");
  auto r = test::Run({GroundApp()});
  EXPECT_EQ(r.exit_code, 2);  // bad usage: a subcommand or a display is needed
  EXPECT_NE(r.err.find("console"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("DISPLAY"), std::string::npos) << r.err;
}

TEST(GroundAppCliTest, BadUsageIsExitCode2) {
  EXPECT_EQ(test::Run({GroundApp(), "scan"}).exit_code, 2);
  EXPECT_EQ(test::Run({GroundApp(), "scan", "acquire", "--bogus"}).exit_code, 2);
  EXPECT_EQ(test::Run({GroundApp(), "archive", "ls"}).exit_code, 2);  // --archive is required
  EXPECT_EQ(test::Run({GroundApp(), "--help"}).exit_code, 0);
  const auto dir = test::TempDir("cli_bad_pose");
  auto pose = test::Run({GroundApp(), "scan", "simulate", "--seed", "1", "--pose", "20,20",
                         "--step", "0.26", "--out", (dir / "s.ply").string(), "--json"});
  EXPECT_EQ(pose.exit_code, 2);
  EXPECT_NE(pose.err.find("--pose"), std::string::npos) << pose.err;
  int events = 0;
  const json error = ParseNdjson(pose.out, &events);
  EXPECT_EQ(error["error"]["code"], "invalid_argument") << pose.out;
  auto off_world = test::Run({GroundApp(), "scan", "simulate", "--seed", "1", "--pose", "500,20,0",
                              "--step", "0.26", "--out", (dir / "s.ply").string()});
  EXPECT_EQ(off_world.exit_code, 2);
  EXPECT_NE(off_world.err.find("--pose 500,20,0"), std::string::npos) << off_world.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.ply"));
  auto step = test::Run({GroundApp(), "scan", "simulate", "--seed", "1", "--pose", "20,20,0",
                         "--step", "-1", "--out", (dir / "s.ply").string()});
  EXPECT_EQ(step.exit_code, 2);
  EXPECT_NE(step.err.find("--step"), std::string::npos) << step.err;
}

TEST(GroundAppCliTest, ScanSimulateWritesTheSimulatorsScanAndItsStats) {
  const auto dir = test::TempDir("cli_simulate");
  const std::string out = (dir / "s.ply").string();
  auto r = test::Run({GroundApp(), "scan", "simulate", "--seed", "7", "--pose", "20,20,0", "--step",
                      "0.26", "--out", out, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int events = 0;
  const json result = ParseNdjson(r.out, &events);
  EXPECT_GE(events, 50);
  ASSERT_TRUE(result.contains("scan")) << r.out;
  EXPECT_EQ(result["out"], out);
  const json& scan = result["scan"];
  EXPECT_EQ(scan["rows"], 154);
  EXPECT_EQ(scan["cols"], 154);
  EXPECT_EQ(scan["world_seed"], 7);
  EXPECT_DOUBLE_EQ(scan["azimuth_step_deg"].get<double>(), 0.26);
  EXPECT_EQ(scan["t_map_base_true"]["translation_m"][0], 20.0);
  const int64_t points = scan["points"].get<int64_t>();
  EXPECT_GT(points, 1000);
  // The device samples every cell of the raster, returns or not, at 2000 points/s.
  EXPECT_NEAR(scan["acquisition_duration_s"].get<double>(), 154.0 * 154.0 / 2000.0, 1e-9);

  // The file holds exactly what the simulator gives for that world, pose and noise seed.
  auto file = io::ReadScan(out);
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  ASSERT_EQ(static_cast<int64_t>(file->size()), points);
  sim::WorldConfig world_config;
  world_config.seed = 7;
  auto world = sim::GenerateWorld(world_config);
  ASSERT_TRUE(world.ok());
  auto T_map_base = sim::RoverPoseOnGround(*world, 20.0, 20.0, 0.0);
  ASSERT_TRUE(T_map_base.ok());
  sim::LidarSimulator lidar(*world, sim::LidarConfig{});
  auto direct = lidar.AcquireFromBase(*T_map_base, scan["noise_seed"].get<uint64_t>());
  ASSERT_TRUE(direct.ok());
  ASSERT_EQ(direct->size(), file->size());
  for (size_t i = 0; i < direct->size(); ++i) {
    ASSERT_EQ(std::memcmp(direct->points_scanner[i].data(), file->points_scanner[i].data(),
                          3 * sizeof(double)),
              0)
        << "point " << i;
    ASSERT_EQ(direct->row[i], file->row[i]);
    ASSERT_EQ(direct->col[i], file->col[i]);
  }

  // Without --json: one human line on stdout, no JSON.
  auto human = test::Run({GroundApp(), "scan", "simulate", "--seed", "7", "--pose", "20,20,0",
                          "--step", "0.26", "--out", out});
  ASSERT_EQ(human.exit_code, 0);
  EXPECT_NE(human.out.find(std::to_string(points) + " points"), std::string::npos) << human.out;
  EXPECT_EQ(human.out.find('{'), std::string::npos);
}

TEST(GroundAppCliTest, AcquireArchivesAndArchiveLsListsIt) {
  const auto dir = test::TempDir("cli_acquire");
  test::ChildProcess server;
  std::string error;
  const std::string address = test::StartRoverServer(
      server, {"--seed", "2", "--start-pose", "50,50,180"}, (dir / "server.err").string(), &error);
  ASSERT_FALSE(address.empty()) << error;
  const std::string archive = (dir / "a.db").string();

  auto r = test::Run(
      {GroundApp(), "scan", "acquire", "--server", address, "--archive", archive, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int events = 0;
  const json result = ParseNdjson(r.out, &events);
  EXPECT_GE(events, 100);  // one per percent of the scan, then fetching and archiving
  ASSERT_TRUE(result.contains("scan")) << r.out;
  EXPECT_EQ(result["server"], address);
  EXPECT_EQ(result["archive"], archive);
  EXPECT_EQ(result["scan"]["archive_id"], 1);
  EXPECT_EQ(result["scan"]["rover_scan_id"], 1);
  EXPECT_GE(result["chunks"].get<int>(), 1);
  const int64_t points = result["scan"]["points"].get<int64_t>();
  EXPECT_GT(points, 1000);

  auto again =
      test::Run({GroundApp(), "scan", "acquire", "--server", address, "--archive", archive});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("archived as scan 2"), std::string::npos) << again.out;

  auto ls = test::Run({GroundApp(), "archive", "ls", "--archive", archive, "--json"});
  ASSERT_EQ(ls.exit_code, 0) << ls.err;
  const json listing = json::parse(ls.out);
  EXPECT_EQ(listing["scan_count"], 2);
  EXPECT_EQ(listing["schema_version"], db::kArchiveSchemaVersion);
  ASSERT_EQ(listing["scans"].size(), 2u);
  EXPECT_EQ(listing["scans"][0]["points"], points);
  EXPECT_EQ(listing["scans"][0]["origin"], address);
  EXPECT_EQ(listing["scans"][1]["rover_scan_id"], 2);
  EXPECT_EQ(listing["scans"][0]["points_crc32"], result["scan"]["points_crc32"]);
  EXPECT_GT(listing["total_points"].get<int64_t>(), points);

  auto human = test::Run({GroundApp(), "archive", "ls", "--archive", archive});
  ASSERT_EQ(human.exit_code, 0);
  EXPECT_NE(human.out.find("2 scans"), std::string::npos) << human.out;

  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(20.0), 0);

  // The rover is gone: a failure (1), and the archive keeps what it had.
  auto gone = test::Run({GroundApp(), "scan", "acquire", "--server", address, "--archive", archive,
                         "--connect-timeout", "0.5", "--json"});
  EXPECT_EQ(gone.exit_code, 1) << gone.err;
  EXPECT_EQ(json::parse(gone.out)["error"]["code"], "unavailable") << gone.out;
  EXPECT_EQ(json::parse(test::Run({GroundApp(), "archive", "ls", "--archive", archive, "--json"})
                            .out)["scan_count"],
            2);
}

TEST(GroundAppCliTest, ArchiveLsRefusesMissingAndForeignFilesWithExitCode2) {
  const auto dir = test::TempDir("cli_archive_bad");
  auto missing =
      test::Run({GroundApp(), "archive", "ls", "--archive", (dir / "none.db").string(), "--json"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(json::parse(missing.out)["error"]["code"], "not_found") << missing.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));

  const std::string text = (dir / "notes.db").string();
  std::ofstream(text) << "these are not the scans you are looking for\n";
  auto foreign = test::Run({GroundApp(), "archive", "ls", "--archive", text});
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_NE(foreign.err.find(text), std::string::npos) << foreign.err;
  EXPECT_NE(foreign.err.find("not a readable SQLite database"), std::string::npos) << foreign.err;
}

}  // namespace
}  // namespace terramesh
