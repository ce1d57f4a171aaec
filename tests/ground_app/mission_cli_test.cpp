// `ground_app mission check|run` as scripts use it, against a real rover_server process on
// loopback (its clock accelerated): a short traverse to a goal 40 m away with NDJSON events and
// the summary; a cost function the rover lacks is exit 2 naming the line; an unreachable rover is
// exit 1; then the faults on the real thing: the rover server killed mid-mission and
// started again where the rover stood (the runner reconnects and opens a new session), then the
// runner itself killed and started again (it resumes the mission from the archive), and the
// goal is still reached with nothing archived twice.
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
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

// From (15, 15) heading 37 deg on world 7, a goal 40 m straight ahead.
std::string MissionText(const std::string& cost_function = "distance_slope") {
  return "name: cli-40m\n"
         "goals:\n"
         "  - {x_m: 46.9, y_m: 39.1, tolerance_m: 1.5}\n"
         "cost_function: " +
         cost_function +
         "\n"
         "segment_length_m: {min: 15, max: 22}\n"
         "approval: {policy: auto, operator: local, max_slope_deg: 30}\n"
         "limits: {max_segments: 8, max_time_s: 600, max_link_retries: 40, link_retry_s: 0.5}\n";
}

struct Server {
  test::ChildProcess child;
  std::string address;
};

void StartServer(Server& s, const std::filesystem::path& dir, const std::string& listen,
                 const std::string& pose, const std::string& name) {
  const std::string config = (dir / "rover.yaml").string();
  std::ofstream(config) << "lease:\n  timeout_s: 2\n";
  std::string error;
  const std::vector<std::string> argv = {(test::BinDir() / "rover_server").string(),
                                         "--listen",
                                         listen,
                                         "--config",
                                         config,
                                         "--seed",
                                         "7",
                                         "--start-pose",
                                         pose};
  ASSERT_TRUE(s.child.Start(argv, (dir / (name + ".err")).string(), &error)) << error;
  auto line = s.child.ReadLine(60.0);
  ASSERT_TRUE(line.has_value()) << test::ReadFile((dir / (name + ".err")).string());
  const std::string prefix = "rover_server listening on ";
  ASSERT_EQ(line->rfind(prefix, 0), 0u) << *line;
  s.address = line->substr(prefix.size());
}

void StopServer(Server& s) {
  if (!s.child.running()) return;
  s.child.Signal(SIGTERM);
  EXPECT_EQ(s.child.Wait(30.0), 0);
}

// Every stdout line is JSON; returns them.
std::vector<json> Lines(const std::string& out) {
  std::vector<json> lines;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    json j = json::parse(line, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << line;
    if (!j.is_discarded()) lines.push_back(std::move(j));
  }
  return lines;
}

TEST(MissionCliTest, CheckRunsAndRefusals) {
  const auto dir = test::TempDir("mission_cli");
  const std::string file = (dir / "m.yaml").string();
  std::ofstream(file) << MissionText();
  auto check = test::Run({GroundApp(), "mission", "check", file, "--json"});
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_EQ(json::parse(check.out)["name"], "cli-40m");
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "name: b\ngoals:\n  - {x_m: 1, y_m: 2}\napproval: {policy: often}\n";
  auto refused = test::Run({GroundApp(), "mission", "check", bad});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find(bad + ":4: approval.policy: 'often' is not one of auto, ask, reject"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(test::Run({GroundApp(), "mission", "run", bad}).exit_code, 2);

  Server server;
  StartServer(server, dir, "127.0.0.1:0", "15,15,37", "server");
  if (HasFatalFailure()) return;
  const std::string archive = (dir / "m.db").string();
  const std::string picture = (dir / "m.png").string();
  auto run = test::Run({GroundApp(), "mission", "run", file, "--server", server.address,
                        "--archive", archive, "--picture", picture, "--json"},
                       300.0);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto lines = Lines(run.out);
  ASSERT_FALSE(lines.empty());
  std::set<std::string> kinds;
  for (const auto& j : lines) {
    if (j.contains("event")) kinds.insert(j["event"].get<std::string>());
  }
  for (const char* k : {"start", "session", "scan", "mesh", "localize", "plan", "approval",
                        "execute", "segment", "goal", "done"}) {
    EXPECT_EQ(kinds.count(k), 1u) << "no " << k << " event";
  }
  const json summary = lines.back()["summary"];
  ASSERT_TRUE(summary.is_object()) << lines.back().dump();
  EXPECT_EQ(summary["outcome"], "goal_reached") << summary["reason"];
  EXPECT_GE(summary["segments_driven"].get<int>(), 2);  // 40 m in segments of at most 22 m
  EXPECT_GT(summary["distance_driven_m"].get<double>(), 38.0);
  EXPECT_LT(summary["final_to_goal_estimated_m"].get<double>(), 1.5);
  EXPECT_LT(summary["final_to_goal_true_m"].get<double>(), 4.0);
  EXPECT_GT(summary["stage_s"]["execute"].get<double>(), 0.0);
  EXPECT_EQ(summary["picture"], picture);
  EXPECT_TRUE(std::filesystem::file_size(picture) > 10000);
  {
    auto a = db::Archive::Open(archive);
    ASSERT_TRUE(a.ok());
    auto missions = a->ListMissions();
    ASSERT_EQ(missions->size(), 1u);
    EXPECT_EQ(missions->front().status, db::MissionStatus::kGoalReached);
    const int64_t m = missions->front().id;
    EXPECT_EQ(static_cast<int>(a->ListScans(m)->size()), summary["scans"].get<int>());
    EXPECT_GT(*a->TelemetryCount(m), 20);
    EXPECT_EQ(static_cast<int>(a->ListExecutions(m)->size()),
              summary["segments_driven"].get<int>());
    EXPECT_TRUE(a->IntegrityCheck().ok());
  }
  // Human output: one line per event and the summary.
  auto human = test::Run({GroundApp(), "archive", "show", "--archive", archive, "mission", "1"});
  EXPECT_EQ(human.exit_code, 0);
  EXPECT_NE(human.out.find("goal_reached"), std::string::npos) << human.out;

  // A cost function the rover does not have: the file's line, exit 2.
  const std::string unknown = (dir / "unknown.yaml").string();
  std::ofstream(unknown) << MissionText("cheapest");
  auto bad_cost = test::Run({GroundApp(), "mission", "run", unknown, "--server", server.address,
                             "--archive", (dir / "u.db").string(), "--picture", "-"});
  EXPECT_EQ(bad_cost.exit_code, 2) << bad_cost.err;
  EXPECT_NE(bad_cost.err.find(unknown + ":4: cost_function: 'cheapest' is not one of the rover's"),
            std::string::npos)
      << bad_cost.err;
  StopServer(server);

  // Nobody answers: exit 1, and why.
  const std::string lonely = (dir / "lonely.yaml").string();
  std::ofstream(lonely) << "name: lonely\ngoals: [{x_m: 1, y_m: 2}]\n"
                           "limits: {max_link_retries: 1, link_retry_s: 0.1}\n";
  auto gone =
      test::Run({GroundApp(), "mission", "run", lonely, "--server", server.address, "--archive",
                 (dir / "l.db").string(), "--connect-timeout", "0.3", "--json"});
  EXPECT_EQ(gone.exit_code, 1) << gone.err;
  EXPECT_NE(gone.err.find("unreachable"), std::string::npos) << gone.err;
}

// Reads the runner's NDJSON until an event satisfies `done`; returns it (or null on EOF).
json WaitForEvent(test::ChildProcess& runner, const std::function<bool(const json&)>& done,
                  double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    auto line = runner.ReadLine(timeout_s);
    if (!line) return nullptr;
    json j = json::parse(*line, nullptr, false);
    if (!j.is_discarded() && j.contains("event") && done(j)) return j;
  }
  return nullptr;
}

TEST(MissionCliTest, SurvivesAServerRestartAndARunnerCrashWithoutDuplicates) {
  const auto dir = test::TempDir("mission_faults");
  const std::string file = (dir / "m.yaml").string();
  std::ofstream(file) << MissionText();
  const std::string archive = (dir / "m.db").string();
  Server first;
  StartServer(first, dir, "127.0.0.1:0", "15,15,37", "first");
  if (HasFatalFailure()) return;
  const std::string address = first.address;
  const std::vector<std::string> argv = {GroundApp(),
                                         "mission",
                                         "run",
                                         file,
                                         "--server",
                                         address,
                                         "--archive",
                                         archive,
                                         "--json",
                                         "--picture",
                                         (dir / "m.png").string()};
  test::ChildProcess runner;
  std::string error;
  ASSERT_TRUE(runner.Start(argv, (dir / "runner1.err").string(), &error)) << error;
  const json segment = WaitForEvent(
      runner, [](const json& j) { return j["event"] == "segment"; }, 120.0);
  ASSERT_FALSE(segment.is_null()) << test::ReadFile((dir / "runner1.err").string());

  // The rover server dies; a new one starts where the rover stood, on the same port.
  first.child.Signal(SIGKILL);
  first.child.Wait(10.0);
  std::ostringstream pose;
  pose << segment["position_m"][0].get<double>() << "," << segment["position_m"][1].get<double>()
       << "," << segment["yaw_deg"].get<double>();
  Server second;
  StartServer(second, dir, address, pose.str(), "second");
  if (HasFatalFailure()) return;
  const json session = WaitForEvent(
      runner,
      [](const json& j) {
        return j["event"] == "session" &&
               j["message"].get<std::string>().rfind("session 2 ", 0) == 0;
      },
      120.0);
  ASSERT_FALSE(session.is_null()) << test::ReadFile((dir / "runner1.err").string());
  const json localized = WaitForEvent(
      runner, [](const json& j) { return j["event"] == "localize"; }, 120.0);
  ASSERT_FALSE(localized.is_null());

  // Now the runner dies mid-cycle; started again, it resumes the mission.
  runner.Signal(SIGKILL);
  runner.Wait(10.0);
  auto resumed = test::Run(argv, 300.0);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto lines = Lines(resumed.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front()["event"], "resume");
  const json summary = lines.back()["summary"];
  EXPECT_EQ(summary["outcome"], "goal_reached") << summary.dump();
  EXPECT_TRUE(summary["resumed"].get<bool>());
  EXPECT_EQ(summary["sessions"], 2);
  StopServer(second);

  auto a = db::Archive::Open(archive);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a->IntegrityCheck().ok());
  auto missions = a->ListMissions();
  ASSERT_EQ(missions->size(), 1u);
  const int64_t m = missions->front().id;
  EXPECT_EQ(missions->front().status, db::MissionStatus::kGoalReached);
  // No rover scan is archived twice: within a session each rover scan id appears once.
  std::set<std::pair<std::string, int64_t>> seen;
  const auto scans = a->ListScans(m);
  for (const auto& s : *scans) {
    const std::string prefix = s.origin.request_id.substr(0, s.origin.request_id.find(".c"));
    EXPECT_TRUE(seen.insert({prefix, s.origin.rover_scan_id}).second)
        << "scan " << s.origin.rover_scan_id << " of " << prefix << " archived twice";
  }
  EXPECT_GE(scans->size(), 3u);
  int reached = 0;
  double distance = 0.0;
  auto executions = a->ListExecutions(m);
  ASSERT_TRUE(executions.ok());
  for (const db::ExecutionRecord& e : executions.value()) {
    reached += e.outcome == "reached";
    distance += e.distance_m;
  }
  EXPECT_EQ(reached, summary["segments_driven"].get<int>());
  EXPECT_NEAR(distance, summary["distance_driven_m"].get<double>(), 1e-9);
  EXPECT_GT(distance, 38.0);
  EXPECT_EQ(*a->database().QueryInt("SELECT COUNT(*) FROM events WHERE kind = 'session'"), 2);
  EXPECT_GT(*a->database().QueryInt(
                "SELECT COUNT(*) FROM telemetry WHERE rover_session = 2 AND mission_id = " +
                std::to_string(m)),
            0);
}

}  // namespace
}  // namespace terramesh
