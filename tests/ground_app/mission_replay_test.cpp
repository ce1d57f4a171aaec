// `rover_server --replay ARCHIVE` against the real thing: a short mission is run on the simulator
// and archived; a second rover_server replays that archive's mission through its LIDAR driver and
// `ground_app mission run` (the same mission file) drives it. The runner's archive of the replay
// holds the original's scans, point for point and in order (per-scan CRC, the points, the
// archived poses), each naming the archive and scan it came from; the replayed archive is not
// written. Then the bad inputs: each is exit 2 naming what was wrong.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "db/archive.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

using nlohmann::json;

std::string GroundApp() { return (test::BinDir() / "ground_app").string(); }
std::string RoverServer() { return (test::BinDir() / "rover_server").string(); }

// From (15, 15) heading 37 deg on world 7, a goal 18 m straight ahead: one segment, two stops.
constexpr const char* kMission =
    "name: replay-18m\n"
    "goals:\n"
    "  - {x_m: 29.38, y_m: 25.83, tolerance_m: 1.5}\n"
    "cost_function: distance_slope\n"
    "segment_length_m: {min: 10, max: 22}\n"
    "approval: {policy: auto, operator: local, max_slope_deg: 30}\n"
    "limits: {max_segments: 4, max_time_s: 600, max_link_retries: 40, link_retry_s: 0.5}\n";

// Starts rover_server (--listen 127.0.0.1:0 --seed 7, then `flags`), runs `ground_app mission run
// FILE` against it into `archive`, stops the server; returns the run's summary (null on failure).
json RunMissionOn(const std::filesystem::path& dir, const std::vector<std::string>& flags,
                  const std::string& name, const std::string& file, const std::string& archive) {
  std::vector<std::string> argv = {RoverServer(), "--listen", "127.0.0.1:0", "--seed", "7"};
  argv.insert(argv.end(), flags.begin(), flags.end());
  test::ChildProcess server;
  std::string error;
  const std::string err = (dir / (name + ".err")).string();
  EXPECT_TRUE(server.Start(argv, err, &error)) << error;
  auto line = server.ReadLine(60.0);
  const std::string prefix = "rover_server listening on ";
  if (!line || line->rfind(prefix, 0) != 0) {
    ADD_FAILURE() << name << ": " << test::ReadFile(err);
    return nullptr;
  }
  auto run =
      test::Run({GroundApp(), "mission", "run", file, "--server", line->substr(prefix.size()),
                 "--archive", archive, "--picture", "-", "--json"},
                300.0);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(30.0), 0);
  std::istringstream in(run.out);
  std::string out, last;
  while (std::getline(in, out)) last = out;
  const json j = json::parse(last, nullptr, false);
  return j.is_object() && j.contains("summary") ? j["summary"] : json();
}

json Digest(const std::string& archive) {
  auto d = test::Run({GroundApp(), "archive", "digest", "--archive", archive, "1", "--json"});
  EXPECT_EQ(d.exit_code, 0) << d.err;
  return json::parse(d.out, nullptr, false);
}

TEST(MissionCliReplayTest, AReplayedArchiveServesTheSameScansInOrder) {
  const auto dir = test::TempDir("mission_replay");
  const std::string file = (dir / "m.yaml").string();
  std::ofstream(file) << kMission;
  const std::string original = (dir / "original.db").string();
  const std::string replayed = (dir / "replayed.db").string();

  const json first = RunMissionOn(dir, {"--start-pose", "15,15,37"}, "sim", file, original);
  ASSERT_TRUE(first.is_object());
  ASSERT_EQ(first["outcome"], "goal_reached") << first.dump();
  ASSERT_GE(first["scans"].get<int>(), 2);
  const json digest_before = Digest(original);

  // No --start-pose: the replaying rover starts where the first archived scan was taken.
  const json second =
      RunMissionOn(dir, {"--replay", original, "--replay-mission", "1"}, "replay", file, replayed);
  ASSERT_TRUE(second.is_object());
  EXPECT_EQ(second["outcome"], "goal_reached") << second.dump();
  EXPECT_EQ(second["scans"], first["scans"]);
  // Started where the first scan was taken (the archived truth), the simulated body drives the
  // original's traverse again.
  EXPECT_NEAR(second["distance_driven_m"].get<double>(), first["distance_driven_m"].get<double>(),
              1e-3);
  EXPECT_NEAR(second["final_to_goal_true_m"].get<double>(),
              first["final_to_goal_true_m"].get<double>(), 1e-3);

  auto a = db::Archive::Open(original, {.create_if_missing = false, .read_only = true});
  auto b = db::Archive::Open(replayed, {.create_if_missing = false, .read_only = true});
  ASSERT_TRUE(a.ok() && b.ok());
  auto scans_a = a->ListScans(1);
  auto scans_b = b->ListScans(1);
  ASSERT_TRUE(scans_a.ok() && scans_b.ok());
  ASSERT_EQ(scans_a->size(), scans_b->size());
  for (size_t i = 0; i < scans_a->size(); ++i) {
    const db::ArchivedScan& x = (*scans_a)[i];
    const db::ArchivedScan& y = (*scans_b)[i];
    EXPECT_NE(x.stats.points_crc32, 0u);
    EXPECT_EQ(y.stats.points_crc32, x.stats.points_crc32) << "scan " << i;
    EXPECT_EQ(y.stats.points, x.stats.points) << "scan " << i;
    EXPECT_EQ(y.stats.source, "archive " + original + " scan " + std::to_string(x.archive_id));
    EXPECT_EQ(x.stats.source, "sim");
    // The archived scanner pose is the replayed scan's estimate (to the last bits: the wire
    // carries a pose as translation and quaternion, so each trip to an archive may move an ulp).
    EXPECT_LT((y.stats.T_map_scanner_estimated.matrix() - x.stats.T_map_scanner_estimated.matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12)
        << "scan " << i;
    auto px = a->LoadScan(x.archive_id);
    auto py = b->LoadScan(y.archive_id);
    ASSERT_TRUE(px.ok() && py.ok());
    EXPECT_EQ(px->points_scanner, py->points_scanner) << "scan " << i;
  }
  const json digest_a = Digest(original);
  const json digest_b = Digest(replayed);
  EXPECT_EQ(digest_b["parts"]["scans"]["rows"], digest_a["parts"]["scans"]["rows"]);
  // The replayed archive was opened read-only: nothing in it changed.
  EXPECT_EQ(digest_a, digest_before);
}

TEST(MissionCliReplayTest, BadInputIsExitTwoNamingIt) {
  const auto dir = test::TempDir("mission_replay_bad");
  const std::string empty = (dir / "empty.db").string();
  {
    auto archive = db::Archive::Open(empty);
    ASSERT_TRUE(archive.ok());
    db::MissionRecord m;
    m.name = "no-scans";
    m.mission_file = "name: no-scans\n";
    m.file_hash = "h";
    m.uid = "u";
    ASSERT_TRUE(archive->AddMission(m).ok());
    m.name = "other";
    m.uid = "v";
    ASSERT_TRUE(archive->AddMission(m).ok());
  }
  const std::string text = (dir / "notes.txt").string();
  std::ofstream(text) << "not an archive\n";
  std::filesystem::create_directories(dir / "scans");
  const std::string missing = (dir / "missing.db").string();
  const struct {
    std::vector<std::string> flags;
    std::string message;
  } cases[] = {
      {{"--replay", empty, "--scans", (dir / "scans").string()},
       "both replace the LIDAR: give one"},
      {{"--replay", missing}, missing},
      {{"--replay", text}, text},
      {{"--replay", empty, "--replay-mission", "9"},
       "no mission 9 (the archive holds 1 'no-scans', 2 'other')"},
      {{"--replay", empty}, "the archive holds 2 missions"},
      {{"--replay", empty, "--replay-mission", "1"}, "mission 1 'no-scans' has no scans"},
      {{"--replay-mission", "1"}, "replay.mission: 1 without replay.archive"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> argv = {RoverServer(), "--listen", "127.0.0.1:0"};
    argv.insert(argv.end(), c.flags.begin(), c.flags.end());
    auto r = test::Run(argv, 60.0);
    EXPECT_EQ(r.exit_code, 2) << c.flags[0] << " " << c.flags.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("listening"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(missing));  // never created by a read-only open
}

}  // namespace
}  // namespace terramesh
