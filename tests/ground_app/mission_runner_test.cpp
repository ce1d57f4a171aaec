// The mission runner's logic on an in-process fake rover (fake_rover_link.hpp) whose answers are
// known: a 100 m traverse in 25 m segments with one replan per scan; the limits; the three
// approval policies; lost replies retried with the same request id (nothing done twice, nothing
// archived twice); a server restart (a new session, telemetry of both kept); a stopped run
// resumed from the archive to the same totals as an uninterrupted one; bad cost functions naming
// the mission file's line. The real rover_server is exercised by mission_cli_test.cpp.
#include "ground_app/link/mission_runner.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <tuple>

#include <gtest/gtest.h>

#include "tests/ground_app/fake_rover_link.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::ground {
namespace {

using test::FakeRover;
using test::Fault;

// From (10, 10) to (90, 70): exactly 100 m.
constexpr const char* kMission = R"(name: fake-100m
goals:
  - {x_m: 90, y_m: 70, tolerance_m: 0.5}
cost_function: distance_slope
cost_parameters:
  slope_weight: 2.0
segment_length_m: {min: 20, max: 30}
approval:
  policy: auto
  operator: fake-operator
  max_slope_deg: 20
limits:
  max_segments: 10
  max_time_s: 100000
  max_link_retries: 3
  link_retry_s: 0.01
)";

MissionSpec Spec(const std::string& text = kMission) {
  auto spec = ParseMission(text, "m.yaml");
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  return *spec;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

struct Harness {
  std::filesystem::path dir = test::TempDir("mission_runner");
  FakeRover rover;
  std::vector<MissionEvent> events;
  double clock_s = 1000.0;
  std::function<bool(const MissionEvent&)> stop_when;
  std::vector<std::string> answers;
  std::vector<std::string> prompts;

  explicit Harness(test::FakeRoverConfig config = {}) : rover(config) {}

  MissionRunOptions Options() {
    MissionRunOptions o;
    o.server = "fake:1";
    o.archive = (dir / "m.db").string();
    o.picture = (dir / "m.png").string();
    o.on_event = [this](const MissionEvent& e) {
      events.push_back(e);
      clock_s += 1.0;
      return !stop_when || !stop_when(e);
    };
    o.ask_operator = [this](const std::string& prompt) {
      prompts.push_back(prompt);
      if (answers.empty()) return std::string();
      std::string a = answers.front();
      answers.erase(answers.begin());
      return a;
    };
    o.now_s = [this] { return clock_s; };
    o.sleep_s = [](double) {};
    return o;
  }
  Result<MissionResult> Run(const MissionSpec& spec) {
    return RunMission(spec, Options(),
                      [this](const std::string& address) { return rover.Connect(address); });
  }
  db::Archive Archive() {
    auto a = db::Archive::Open((dir / "m.db").string());
    EXPECT_TRUE(a.ok());
    return std::move(*a);
  }
  int64_t Count(const std::string& sql) {
    auto a = Archive();
    return *a.database().QueryInt(sql);
  }
  int EventsOf(const std::string& kind) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind;
    return n;
  }
};

TEST(MissionRunnerTest, ReachesAGoal100mAwayInFourSegmentsArchivingEveryStep) {
  Harness h;
  auto r = h.Run(Spec());
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->outcome, MissionOutcome::kGoalReached) << r->reason;
  // 100 m in at most 30 m segments: 4 of 25 m, replanned after each (25 + 25 + 25 + 25).
  EXPECT_EQ(r->segments_driven, 4);
  EXPECT_NEAR(r->distance_driven_m, 100.0, 1e-9);
  EXPECT_EQ(r->cycles, 5);  // the fifth scan finds the rover at the goal
  EXPECT_EQ(r->scans, 5);
  EXPECT_EQ(r->plans, 4);
  EXPECT_EQ(r->goals_reached, 1);
  EXPECT_FALSE(r->resumed);
  EXPECT_EQ(r->link_losses, 0);
  ASSERT_TRUE(r->final_to_goal_true_m.has_value());
  EXPECT_NEAR(*r->final_to_goal_true_m, 0.0, 1e-9);
  EXPECT_NEAR(*r->final_estimate_error_m, 0.0, 1e-9);
  EXPECT_EQ(h.rover.scans_taken(), 5);
  EXPECT_EQ(h.rover.executions_driven(), 4);
  EXPECT_NEAR(h.rover.odometer_m(), 100.0, 1e-9);

  auto a = h.Archive();
  auto mission = a.GetMission(r->mission_id);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->status, db::MissionStatus::kGoalReached);
  EXPECT_EQ(mission->uid.size(), 16u);
  ASSERT_TRUE(mission->goals[0].reached_at.has_value());
  EXPECT_EQ(a.ListScans(r->mission_id)->size(), 5u);
  EXPECT_EQ(a.ListMeshes(r->mission_id)->size(), 6u);  // 5 scan meshes + the composite map
  const auto plans = a.ListPlans(r->mission_id);
  ASSERT_EQ(plans->size(), 4u);
  // Each plan covers what is left: 100, 75, 50, 25 m in 4, 3, 2, 1 segments of 25 m.
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR((*plans)[i].length_m, 100.0 - 25.0 * static_cast<double>(i), 1e-9);
    EXPECT_EQ((*plans)[i].segments.size(), 4 - i);
    EXPECT_EQ((*plans)[i].cost_function, "distance_slope");
    EXPECT_EQ((*plans)[i].cost_parameters.size(), 2u);
    const auto approvals = a.ListApprovals((*plans)[i].id);
    ASSERT_EQ(approvals->size(), 1u);
    EXPECT_EQ((*approvals)[0].decision, db::Decision::kApproved);
    EXPECT_EQ((*approvals)[0].operator_name, "fake-operator");
    EXPECT_EQ((*approvals)[0].policy, "auto");
    EXPECT_EQ((*approvals)[0].segment_hash, (*plans)[i].segments[0].segment_hash);
  }
  const auto executions = a.ListExecutions(r->mission_id);
  ASSERT_EQ(executions->size(), 4u);
  for (const auto& e : *executions) {
    EXPECT_EQ(e.outcome, "reached");
    EXPECT_NEAR(e.distance_m, 25.0, 1e-9);
    EXPECT_TRUE(e.ended_at.has_value());
  }
  // Telemetry: every sample the rover sent while the runner listened.
  EXPECT_EQ(*a.TelemetryCount(r->mission_id), h.rover.telemetry_pushed());
  EXPECT_GT(h.rover.telemetry_pushed(), 40);
  const auto path = a.PlannedVersusDriven(r->mission_id);
  ASSERT_TRUE(path.ok());
  ASSERT_EQ(path->segments.size(), 4u);
  EXPECT_NEAR(path->segments.back().planned.waypoints_map.back().x(), 90.0, 1e-9);
  EXPECT_NEAR(path->driven_true.back().y(), 70.0, 1e-9);
  EXPECT_EQ(path->scan_positions.size(), 5u);
  EXPECT_EQ(a.ListEvents(r->mission_id)->empty(), false);
  // The picture exists and is a PNG.
  ASSERT_EQ(r->picture_path, (h.dir / "m.png").string());
  const std::string png = ReadBytes(r->picture_path);
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_GE(h.EventsOf("segment"), 4);
  EXPECT_EQ(h.EventsOf("goal"), 1);
  const std::string summary = FormatSummary(*r);
  EXPECT_NE(summary.find("GOAL REACHED"), std::string::npos) << summary;
  EXPECT_NE(summary.find("100.0 m in 4 segments"), std::string::npos) << summary;
}

TEST(MissionRunnerTest, SegmentAndTimeLimitsFailTheMissionSayingWhich) {
  {
    Harness h;
    auto r = h.Run(Spec(Replace(kMission, "max_segments: 10", "max_segments: 2")));
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
    EXPECT_NE(r->reason.find("segment limit 2 (limits.max_segments)"), std::string::npos)
        << r->reason;
    EXPECT_NE(r->reason.find("50.0 m away"), std::string::npos) << r->reason;
    EXPECT_EQ(h.rover.executions_driven(), 2);
    auto a = h.Archive();
    auto m = a.GetMission(r->mission_id);
    EXPECT_EQ(m->status, db::MissionStatus::kFailed);
    EXPECT_EQ(m->outcome, r->reason);
  }
  {
    // Every event advances the fake clock 1 s: a 30 s limit stops it within the first cycles.
    Harness h;
    auto r = h.Run(Spec(Replace(kMission, "max_time_s: 100000", "max_time_s: 30")));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
    EXPECT_NE(r->reason.find("time limit 30 s (limits.max_time_s)"), std::string::npos)
        << r->reason;
    EXPECT_LT(h.rover.executions_driven(), 4);
  }
  {
    Harness h;
    auto r = h.Run(Spec(Replace(kMission, "max_time_s: 100000", "max_replans: 1")));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
    EXPECT_NE(r->reason.find("plan limit 1 (limits.max_replans)"), std::string::npos) << r->reason;
    EXPECT_EQ(h.rover.plans_made(), 1);
  }
}

TEST(MissionRunnerTest, AutoApprovalRejectsASegmentOverTheSlopeLimit) {
  test::FakeRoverConfig steep;
  steep.segment_slope_rad = DegToRad(28.6);
  Harness h(steep);
  auto r = h.Run(Spec());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
  EXPECT_NE(r->reason.find("max slope 28.6 deg is over approval.max_slope_deg 20.0"),
            std::string::npos)
      << r->reason;
  EXPECT_EQ(h.rover.executions_driven(), 0);
  auto a = h.Archive();
  const auto plans = a.ListPlans(r->mission_id);
  ASSERT_EQ(plans->size(), 1u);
  const auto approvals = a.ListApprovals((*plans)[0].id);
  ASSERT_EQ(approvals->size(), 1u);
  EXPECT_EQ((*approvals)[0].decision, db::Decision::kRejected);
  EXPECT_NE((*approvals)[0].reason.find("28.6 deg"), std::string::npos);
  EXPECT_TRUE(a.ListExecutions(r->mission_id)->empty());
}

TEST(MissionRunnerTest, AskPolicyTakesTheOperatorsWord) {
  Harness h;
  h.answers = {"approve", "  approve\n", "reject dust on the lens"};
  auto r = h.Run(Spec(Replace(kMission, "policy: auto", "policy: ask")));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
  EXPECT_NE(r->reason.find("rejected by fake-operator (ask): dust on the lens"), std::string::npos)
      << r->reason;
  EXPECT_EQ(h.rover.executions_driven(), 2);
  ASSERT_EQ(h.prompts.size(), 3u);
  EXPECT_NE(h.prompts[0].find("25.0 m from (10.0, 10.0) to (30.0, 25.0)"), std::string::npos)
      << h.prompts[0];
  EXPECT_NE(h.prompts[0].find("Type approve"), std::string::npos);
  auto a = h.Archive();
  const auto plans = a.ListPlans(r->mission_id);
  ASSERT_EQ(plans->size(), 3u);
  EXPECT_EQ(a.ListApprovals((*plans)[0].id)->front().policy, "ask");
  EXPECT_EQ(a.ListApprovals((*plans)[2].id)->front().decision, db::Decision::kRejected);
  EXPECT_EQ(a.ListApprovals((*plans)[2].id)->front().reason, "dust on the lens");

  // No answer (end of input) is no approval.
  Harness silent;
  auto quiet = silent.Run(Spec(Replace(kMission, "policy: auto", "policy: ask")));
  ASSERT_TRUE(quiet.ok());
  EXPECT_EQ(quiet->outcome, MissionOutcome::kFailed);
  EXPECT_NE(quiet->reason.find("no answer from the operator"), std::string::npos) << quiet->reason;
  EXPECT_EQ(silent.rover.executions_driven(), 0);
}

TEST(MissionRunnerTest, RejectPolicyPlansArchivesAndDrivesNothing) {
  Harness h;
  auto r = h.Run(Spec(Replace(kMission, "policy: auto", "policy: reject")));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
  EXPECT_NE(r->reason.find("the mission's approval policy is reject"), std::string::npos);
  EXPECT_EQ(h.rover.executions_driven(), 0);
  EXPECT_EQ(h.rover.plans_made(), 1);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM approvals WHERE decision = 'rejected'"), 1);
}

TEST(MissionRunnerTest, LostRepliesAreRetriedWithTheSameRequestIdAndNothingIsDoneTwice) {
  Harness h;
  // Replies lost after the rover did the work (the dangerous case), and calls lost before it.
  h.rover.InjectFault("AcquireScan", 2, Fault::kReplyLostAfter);
  h.rover.InjectFault("BuildMesh", 3, Fault::kReplyLostBefore);
  h.rover.InjectFault("PlanPath", 2, Fault::kReplyLostAfter);
  h.rover.InjectFault("ApproveSegment", 3, Fault::kReplyLostAfter);
  h.rover.InjectFault("ExecuteSegment", 2, Fault::kReplyLostAfter);
  h.rover.InjectFault("Localize", 4, Fault::kReplyLostAfter);
  auto r = h.Run(Spec());
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->outcome, MissionOutcome::kGoalReached) << r->reason;
  EXPECT_EQ(r->link_losses, 6);
  // The rover did each thing once, and the archive holds each once.
  EXPECT_EQ(h.rover.scans_taken(), 5);
  EXPECT_EQ(h.rover.plans_made(), 4);
  EXPECT_EQ(h.rover.executions_driven(), 4);
  EXPECT_NEAR(h.rover.odometer_m(), 100.0, 1e-9);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM scans"), 5);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM plans"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM approvals"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM executions"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM meshes"), 6);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM telemetry"), h.rover.telemetry_pushed());
  EXPECT_EQ(h.rover.calls("ExecuteSegment"), 5);  // one retry
  EXPECT_GE(h.EventsOf("link"), 12);              // each loss and each restoration
}

TEST(MissionRunnerTest, ALinkThatStaysDownFailsTheMissionSayingSo) {
  Harness h;
  h.rover.InjectFault("PlanPath", 2, Fault::kReplyLostBefore);
  h.rover.LinkDownFor(1000);  // from the first reconnection on
  auto r = h.Run(Spec());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
  EXPECT_NE(r->reason.find("lost the rover at fake:1: no answer after 4 attempts"),
            std::string::npos)
      << r->reason;
  EXPECT_EQ(h.rover.executions_driven(), 1);

  Harness unreachable;
  unreachable.rover.RefuseConnections(1000);
  auto u = unreachable.Run(Spec());
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->outcome, MissionOutcome::kFailed);
  EXPECT_NE(u->reason.find("the rover server is unreachable"), std::string::npos) << u->reason;
}

TEST(MissionRunnerTest, AServerRestartStartsANewSessionAndKeepsEveryRow) {
  Harness h;
  // The server restarts when the second segment is sent: its plans, scans, lease and clock are
  // gone; the rover stands where it stopped.
  h.rover.InjectFault("ExecuteSegment", 2, Fault::kRestart);
  auto r = h.Run(Spec());
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->outcome, MissionOutcome::kGoalReached) << r->reason;
  EXPECT_EQ(h.rover.restarts(), 1);
  EXPECT_EQ(r->sessions, 2);
  EXPECT_EQ(h.rover.executions_driven(), 4);
  EXPECT_NEAR(r->distance_driven_m, 100.0, 1e-9);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM events WHERE kind = 'session'"), 2);
  // The interrupted segment is archived as such, and the telemetry of both sessions is kept even
  // though the restarted rover's clock started again at zero.
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM executions WHERE outcome = 'interrupted'"), 1);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM executions WHERE outcome = 'reached'"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM telemetry"), h.rover.telemetry_pushed());
  EXPECT_GT(h.Count("SELECT COUNT(*) FROM telemetry WHERE rover_session = 1"), 0);
  EXPECT_GT(h.Count("SELECT COUNT(*) FROM telemetry WHERE rover_session = 2"), 0);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM scans"), h.rover.scans_taken());
}

TEST(MissionRunnerTest, AStoppedRunResumesFromTheArchiveToTheSameTotals) {
  Harness h;
  int segments = 0;
  h.stop_when = [&](const MissionEvent& e) { return e.kind == "segment" && ++segments == 2; };
  auto first = h.Run(Spec());
  ASSERT_TRUE(first.ok()) << first.error().ToString();
  EXPECT_EQ(first->outcome, MissionOutcome::kInterrupted);
  EXPECT_EQ(h.rover.executions_driven(), 2);
  {
    auto a = h.Archive();
    EXPECT_EQ(a.GetMission(first->mission_id)->status, db::MissionStatus::kRunning);
  }
  h.stop_when = nullptr;
  auto second = h.Run(Spec());
  ASSERT_TRUE(second.ok()) << second.error().ToString();
  EXPECT_EQ(second->outcome, MissionOutcome::kGoalReached) << second->reason;
  EXPECT_TRUE(second->resumed);
  EXPECT_EQ(second->mission_id, first->mission_id);
  EXPECT_EQ(second->sessions, 1);  // the same rover server: the same session
  // The same totals as one uninterrupted run: 5 scans, 4 plans, 4 segments, 100 m.
  EXPECT_EQ(h.rover.scans_taken(), 5);
  EXPECT_EQ(h.rover.plans_made(), 4);
  EXPECT_EQ(h.rover.executions_driven(), 4);
  EXPECT_EQ(second->segments_driven, 4);
  EXPECT_NEAR(second->distance_driven_m, 100.0, 1e-9);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM scans"), 5);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM plans"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM approvals"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM executions"), 4);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM missions"), 1);
  EXPECT_EQ(h.Count("SELECT COUNT(*) FROM telemetry"), h.rover.telemetry_pushed());
  // A finished mission is not resumed: the same file starts a new one.
  auto third = h.Run(Spec());
  ASSERT_TRUE(third.ok());
  EXPECT_FALSE(third->resumed);
  EXPECT_NE(third->mission_id, first->mission_id);
}

TEST(MissionRunnerTest, ACostFunctionOrParameterTheRoverLacksIsABadMissionFile) {
  Harness h;
  auto unknown =
      h.Run(Spec(Replace(kMission, "cost_function: distance_slope", "cost_function: shortest")));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(unknown.error().message.find(
                "m.yaml:4: cost_function: 'shortest' is not one of the rover's: distance, "
                "distance_slope"),
            std::string::npos)
      << unknown.error().message;
  auto param = h.Run(Spec(Replace(kMission, "slope_weight: 2.0", "slope_wieght: 2.0")));
  ASSERT_FALSE(param.ok());
  EXPECT_NE(param.error().message.find("m.yaml:6: cost_parameters.slope_wieght: not a parameter "
                                       "of distance_slope (slope_weight, max_slope_deg)"),
            std::string::npos)
      << param.error().message;
  auto range = h.Run(Spec(Replace(kMission, "slope_weight: 2.0", "slope_weight: -1")));
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find("is outside [0.000, 1000.000] 1/rad"), std::string::npos)
      << range.error().message;
  EXPECT_EQ(h.rover.scans_taken(), 0);
}

TEST(MissionRunnerTest, TwoGoalsAreDrivenInOrder) {
  Harness h;
  auto r = h.Run(Spec(Replace(kMission, "  - {x_m: 90, y_m: 70, tolerance_m: 0.5}",
                              "  - {x_m: 40, y_m: 50, tolerance_m: 0.5}\n"
                              "  - {x_m: 100, y_m: 50}")));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->outcome, MissionOutcome::kGoalReached) << r->reason;
  EXPECT_EQ(r->goals_reached, 2);
  EXPECT_EQ(r->reason, "all 2 goals reached");
  // (10, 10) -> (40, 50) is 50 m (2 x 25); then 60 m to (100, 50) (2 x 30).
  EXPECT_EQ(r->segments_driven, 4);
  EXPECT_NEAR(r->distance_driven_m, 110.0, 1e-9);
  const Eigen::Vector3d end = h.rover.pose();
  EXPECT_NEAR(end.x(), 100.0, 1e-9);
  EXPECT_NEAR(end.y(), 50.0, 1e-9);
  auto a = h.Archive();
  const auto goals = a.GetMission(r->mission_id)->goals;
  ASSERT_EQ(goals.size(), 2u);
  ASSERT_TRUE(goals[0].reached_at && goals[1].reached_at);
  EXPECT_LE(*goals[0].reached_at, *goals[1].reached_at);
}

TEST(MissionRunnerTest, APlanThatIsNotTheOneAskedForIsNeverDriven) {
  for (const auto& [goal_off, start_off, says] :
       {std::tuple{20.0, 0.0, "m from the goal asked for: refusing it"},
        std::tuple{0.0, 5.0, "m from the rover: refusing it"}}) {
    test::FakeRoverConfig wrong;
    wrong.plan_goal_offset_m = goal_off;
    wrong.plan_start_offset_m = start_off;
    Harness h(wrong);
    auto r = h.Run(Spec());
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_EQ(r->outcome, MissionOutcome::kFailed);
    EXPECT_NE(r->reason.find(says), std::string::npos) << r->reason;
    EXPECT_EQ(h.rover.executions_driven(), 0);
  }
}

TEST(MissionRunnerTest, AMissionForAnotherIdentityStopsBeforeMoving) {
  Harness h;
  auto r = h.Run(Spec(Replace(kMission, "operator: fake-operator", "operator: somebody-else")));
  ASSERT_FALSE(r.ok() && r->outcome == MissionOutcome::kGoalReached);
  const std::string why = r.ok() ? r->reason : r.error().message;
  EXPECT_NE(why.find("knows this ground station as 'fake-operator'"), std::string::npos) << why;
  EXPECT_EQ(h.rover.scans_taken(), 0);
  EXPECT_EQ(h.rover.executions_driven(), 0);
}

TEST(MissionRunnerTest, TheFinalErrorAgainstTheTruthIsReported) {
  test::FakeRoverConfig drifting;
  drifting.drive_error_m = 0.1;  // the truth ends 0.1 m further left after each segment
  Harness h(drifting);
  auto r = h.Run(Spec());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, MissionOutcome::kGoalReached);
  ASSERT_TRUE(r->final_estimate_error_m.has_value());
  EXPECT_NEAR(*r->final_estimate_error_m, 0.4, 1e-9);
  EXPECT_NEAR(*r->final_to_goal_true_m, 0.4, 1e-9);
  EXPECT_NEAR(r->final_to_goal_estimated_m, 0.0, 1e-9);
}

}  // namespace
}  // namespace terramesh::ground
