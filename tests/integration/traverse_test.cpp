// The navigation cycle on loopback against a real rover_server process (on the lockstep clock,
// so every run is the same; the wall clock where a deadline or a person's timing matters): a
// client runs the paper's whole stop-scan-plan-go cycle to a
// goal 60 m away while another watches telemetry, and the rover reaches the goal within 0.5 m on
// the simulator's truth; then every refusal of the issue: unapproved, altered, expired segment;
// no lease; stale lease; stale map; E-stop during motion (speed 0 within one control period,
// latched); a dropped client while driving; a silent sensor; a bad goal (NaN, off the map); an
// unknown cost function; a deadline exceeded.
#include <pty.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "common/core/pose.hpp"
#include "common/core/spherical.hpp"
#include "common/io/scan_io.hpp"
#include "proto/convert/mesh_chunks.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/rover_client.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

using namespace std::chrono_literals;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class RoverProcess {
 public:
  RoverProcess(const std::string& name, const std::string& yaml,
               std::vector<std::string> extra = {}) {
    dir_ = test::TempDir(name);
    const std::string config = (dir_ / "rover.yaml").string();
    std::ofstream(config) << yaml;
    extra.insert(extra.begin(), {"--config", config});
    std::string error;
    address_ = test::StartRoverServer(child_, extra, (dir_ / "server.err").string(), &error);
    EXPECT_FALSE(address_.empty()) << error;
  }
  ~RoverProcess() {
    if (!child_.running()) return;
    child_.Signal(SIGTERM);
    EXPECT_EQ(child_.Wait(30.0), 0) << "rover_server did not stop cleanly; stderr: " << log();
  }
  const std::string& address() const { return address_; }
  std::string log() const { return test::ReadFile((dir_ / "server.err").string()); }

 private:
  std::filesystem::path dir_;
  test::ChildProcess child_;
  std::string address_;
};

Eigen::Vector2d XY(const v1::Pose3& p) { return {p.translation_m().x(), p.translation_m().y()}; }

TEST(TraverseTest, TheWholeCycleReachesAGoal60mAwayWithin05m) {
  RoverProcess server("traverse", "");
  ASSERT_FALSE(server.address().empty());
  test::RoverClient client(server.address());
  test::TelemetryRecorder telemetry(server.address(), 20.0);
  v1::LeaseToken lease;
  ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
  client.StartKeepAlive(lease, 1.0);

  v1::RoverStatus status;
  ASSERT_TRUE(client.Status(&status).ok());
  const Eigen::Vector2d start = XY(status.t_map_base_true());
  const Eigen::Vector2d goal = start + Eigen::Vector2d(60.0, 0.0);
  ASSERT_NEAR((goal - start).norm(), 60.0, 1e-9);

  // The cost function is chosen from the rover's own registry.
  grpc::ClientContext list_ctx;
  v1::ListCostFunctionsResponse functions;
  ASSERT_TRUE(
      client.planning->ListCostFunctions(&list_ctx, v1::ListCostFunctionsRequest(), &functions)
          .ok());
  bool found = false;
  for (const auto& f : functions.functions()) found = found || f.name() == "distance_slope";
  ASSERT_TRUE(found);

  // The paper's cycle: survey (scan, mesh, localise: the map updated), plan to the goal, approve
  // the first segment, drive it; the rover surveys again at each segment's end
  // (survey_at_end), until its estimate is at the goal.
  int segments_driven = 0, localized_ok = 0;
  double driven_m = 0.0;
  {
    int64_t scan = 0;
    ASSERT_TRUE(client.Scan(&scan).ok());
    v1::MeshBuilt mesh;
    ASSERT_TRUE(client.Mesh(scan, &mesh).ok());
    EXPECT_GT(mesh.stats().faces(), 1000);
    // Progress streamed stage by stage before the result.
    EXPECT_EQ(client.mesh_stages,
              (std::vector<std::string>{"meshing", "delaunay", "shadow_filter", "decimation"}));
    v1::LocalizeResponse fix;
    const grpc::Status localized = client.Localize(scan, &fix);
    ASSERT_TRUE(localized.ok()) << localized.error_message();
    localized_ok += fix.map_updated() ? 1 : 0;
    std::cout << "start: scan " << scan << " (" << mesh.stats().faces()
              << " faces); localise: " << fix.icp().health() << "; scanner error after "
              << fix.position_error_m() << " m, " << fix.yaw_error_rad() * 57.3 << " deg\n";
  }
  for (int cycle = 0; cycle < 10; ++cycle) {
    ASSERT_TRUE(client.Status(&status).ok());
    const double to_goal = (XY(status.t_map_base_estimated()) - goal).norm();
    if (to_goal < 0.1) break;
    v1::Plan plan;
    const grpc::Status planned = client.Plan(goal.x(), goal.y(), "distance_slope", &plan);
    ASSERT_TRUE(planned.ok()) << planned.error_message();
    ASSERT_GE(plan.segments_size(), 1);
    for (const auto& s : plan.segments()) {
      EXPECT_LE(s.length_m(), 30.0 + 1e-6);
      EXPECT_NE(s.hash(), 0u);
    }
    EXPECT_EQ(plan.map_version(), status.map_version());
    ASSERT_TRUE(client.Approve(lease, plan, 0).ok());
    v1::ExecutionDone done;
    std::vector<v1::ExecutionProgress> progress;
    const grpc::Status executed =
        client.Execute(lease, plan, 0, &done, &progress, 0, 600.0, /*survey_at_end=*/true);
    ASSERT_TRUE(executed.ok()) << executed.error_message();
    EXPECT_EQ(done.outcome(), v1::EXECUTION_OUTCOME_REACHED) << done.message();
    EXPECT_FALSE(progress.empty());
    ASSERT_TRUE(done.has_survey());
    EXPECT_TRUE(done.survey().error().empty()) << done.survey().error();
    EXPECT_GT(done.survey().scan_id(), 0);
    localized_ok += done.survey().localized() ? 1 : 0;
    ++segments_driven;
    driven_m += done.distance_m();
    std::cout << "segment " << plan.segments(0).length_m() << " m of " << plan.length_m()
              << " m planned (" << plan.compute_s() << " s on " << plan.map_faces()
              << " faces): driven " << done.distance_m() << " m in " << done.duration_s()
              << " s (wall " << done.wall_s() << " s), end error " << done.end_error_true_m()
              << " m true; survey scan " << done.survey().scan_id() << ": "
              << done.survey().health() << ", error after " << done.survey().position_error_m()
              << " m\n";
  }
  ASSERT_TRUE(client.Status(&status).ok());
  const double true_error = (XY(status.t_map_base_true()) - goal).norm();
  std::cout << "reached the goal " << true_error << " m off (truth) after " << segments_driven
            << " segments, " << driven_m << " m driven\n";
  EXPECT_LT(true_error, 0.5);
  EXPECT_GE(segments_driven, 3);                 // 60 m in 20-30 m segments
  EXPECT_GE(localized_ok, segments_driven - 1);  // nearly every stop's fix is trusted
  EXPECT_GE(driven_m, 58.0);

  telemetry.Stop();
  const auto samples = telemetry.samples();
  ASSERT_GT(samples.size(), 50u);
  int driving = 0, events = 0;
  double max_v = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const v1::Telemetry& t = samples[i];
    EXPECT_TRUE(t.has_true_pose());
    EXPECT_EQ(t.covariance().values_size(), 36);
    EXPECT_EQ(t.sequence(), static_cast<int64_t>(i) + 1 + t.dropped());
    if (t.state() == v1::ROVER_STATE_DRIVING) ++driving;
    max_v = std::max(max_v, std::abs(t.v_commanded_mps()));
    events += t.events_size();
  }
  EXPECT_GT(driving, 20);
  EXPECT_GT(max_v, 0.1);
  EXPECT_LE(max_v, 0.25 + 1e-9);
  EXPECT_GT(events, 10);  // state changes, scans, plans, approvals, executions
  EXPECT_EQ(client.renewal_failures.load(), 0);
}

// Scan, mesh and localise where the rover stands; the scan joins the map. On the lockstep clock
// the rover's odometry between stops is the same in every run, so so is the fix (the fix gate
// judges the fit, so a good fix at the ICP's iteration cap is applied).
void Survey(test::RoverClient& client, int64_t* joined = nullptr) {
  int64_t scan = 0;
  ASSERT_TRUE(client.Scan(&scan).ok());
  ASSERT_TRUE(client.Mesh(scan).ok());
  v1::LocalizeResponse fix;
  ASSERT_TRUE(client.Localize(scan, &fix).ok());
  ASSERT_TRUE(fix.map_updated()) << "scan " << scan << ": " << fix.icp().health();
  EXPECT_TRUE(fix.fix().accepted()) << fix.fix().reason();
  if (joined != nullptr) *joined = scan;
}

// A plan to a goal dx_m east of the rover (nudged north or south when that spot is a rock or
// otherwise impassable).
v1::Plan PlanAhead(test::RoverClient& client, double dx_m) {
  v1::RoverStatus status;
  EXPECT_TRUE(client.Status(&status).ok());
  const Eigen::Vector2d here = XY(status.t_map_base_estimated());
  v1::Plan plan;
  grpc::Status s;
  for (double dy : {0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0}) {
    plan.Clear();
    s = client.Plan(here.x() + dx_m, here.y() + dy, "distance_slope", &plan);
    if (s.ok()) return plan;
  }
  ADD_FAILURE() << "no plan " << dx_m << " m ahead: " << s.error_message();
  return plan;
}

void ExpectRefused(const grpc::Status& s, grpc::StatusCode code, const std::string& part) {
  EXPECT_EQ(s.error_code(), code) << s.error_message();
  EXPECT_TRUE(Has(s.error_message(), part))
      << "'" << s.error_message() << "' lacks '" << part << "'";
}

TEST(TraverseTest, EveryRefusalNamesItsReason) {
  RoverProcess server("refusals", "lease:\n  timeout_s: 2\n");
  ASSERT_FALSE(server.address().empty());
  test::RoverClient client(server.address());
  v1::LeaseToken lease;
  ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
  client.StartKeepAlive(lease, 0.3);
  int64_t first_scan = 0;
  Survey(client, &first_scan);
  v1::Plan plan = PlanAhead(client, 15.0);
  ASSERT_GE(plan.segments_size(), 1);
  const auto kPre = grpc::StatusCode::FAILED_PRECONDITION;

  // The map: GetMap lists the scan that joined it; the composite streams whole, CRC-checked.
  {
    grpc::ClientContext ctx;
    v1::MapInfo map;
    ASSERT_TRUE(client.mapping->GetMap(&ctx, v1::GetMapRequest(), &map).ok());
    EXPECT_EQ(map.map_version(), 2);
    ASSERT_EQ(map.scans_size(), 1);
    EXPECT_EQ(map.scans(0).scan_id(), first_scan);
    EXPECT_NEAR(map.prior_cell_m(), 0.5, 1e-12);
    EXPECT_GT(map.composite_faces(), map.prior_faces() / 2);
    grpc::ClientContext mesh_ctx;
    v1::GetMeshRequest req;
    req.set_composite_map(true);
    auto reader = client.mapping->GetMesh(&mesh_ctx, req);
    proto::MeshAssembler assembler;
    v1::MeshChunk chunk;
    while (reader->Read(&chunk)) ASSERT_TRUE(assembler.Add(chunk).ok());
    ASSERT_TRUE(reader->Finish().ok());
    auto composite = assembler.Finish();
    ASSERT_TRUE(composite.ok()) << composite.error().ToString();
    EXPECT_EQ(static_cast<int64_t>(composite->faces.size()), map.composite_faces());
    EXPECT_EQ(assembler.stats().frame(), "map");
    EXPECT_EQ(assembler.stats().map_version(), 2);
    int from_scan = 0;
    for (int32_t src : composite->face_source) from_scan += src == first_scan ? 1 : 0;
    EXPECT_GT(from_scan, 1000);  // scan 1's mesh replaced the a-priori faces it covers
  }

  // A retried PlanPath with the same request_id returns the first plan; a new id plans again.
  {
    v1::PlanPathRequest req;
    *req.mutable_lease() = lease;
    req.set_request_id("plan-once");
    req.set_goal_x_m(plan.goal_m().x());
    req.set_goal_y_m(plan.goal_m().y());
    req.set_cost_function("distance_slope");
    v1::Plan a, b, c;
    grpc::ClientContext ca, cb, cc;
    ASSERT_TRUE(client.planning->PlanPath(&ca, req, &a).ok());
    ASSERT_TRUE(client.planning->PlanPath(&cb, req, &b).ok());
    EXPECT_EQ(a.plan_id(), b.plan_id());
    req.set_request_id("plan-twice");
    ASSERT_TRUE(client.planning->PlanPath(&cc, req, &c).ok());
    EXPECT_EQ(c.plan_id(), a.plan_id() + 1);
    // The default search grows from both ends; one-way A* and Dijkstra, asked for, give the same
    // cost and say which ran and from which end.
    EXPECT_EQ(a.algorithm(), v1::SEARCH_ALGORITHM_BIDIRECTIONAL_ASTAR);
    EXPECT_EQ(a.direction(), v1::SEARCH_DIRECTION_BOTH);
    for (auto algorithm : {v1::SEARCH_ALGORITHM_ASTAR, v1::SEARCH_ALGORITHM_DIJKSTRA}) {
      req.set_request_id("plan-" + std::to_string(static_cast<int>(algorithm)));
      req.set_algorithm(algorithm);
      grpc::ClientContext cd;
      v1::Plan d;
      ASSERT_TRUE(client.planning->PlanPath(&cd, req, &d).ok());
      EXPECT_EQ(d.algorithm(), algorithm);
      EXPECT_TRUE(d.direction() == v1::SEARCH_DIRECTION_FORWARD ||
                  d.direction() == v1::SEARCH_DIRECTION_REVERSE)
          << v1::SearchDirection_Name(d.direction());
      EXPECT_NEAR(d.cost(), a.cost(), 1e-9 * a.cost());
      plan = d;
    }
  }

  // Unapproved; no lease.
  ExpectRefused(client.Execute(lease, plan, 0, nullptr, nullptr), kPre, "unapproved");
  ExpectRefused(client.Execute(v1::LeaseToken(), plan, 0, nullptr, nullptr), kPre,
                "no lease given");
  // Altered: approving or executing a hash that is not the segment's.
  ExpectRefused(client.Approve(lease, plan, 0, 600, 0x10), kPre, "altered");
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  ExpectRefused(client.Execute(lease, plan, 0, nullptr, nullptr, 0x10), kPre, "altered");
  // Expired.
  ASSERT_TRUE(client.Approve(lease, plan, 0, 0.3).ok());
  std::this_thread::sleep_for(500ms);
  ExpectRefused(client.Execute(lease, plan, 0, nullptr, nullptr), kPre, "expired");

  // Bad goals and cost functions; a deadline.
  v1::Plan unused;
  ExpectRefused(client.Plan(std::nan(""), 20.0, "distance_slope", &unused),
                grpc::StatusCode::INVALID_ARGUMENT, "goal_x_m");
  ExpectRefused(client.Plan(500.0, 20.0, "distance_slope", &unused), grpc::StatusCode::OUT_OF_RANGE,
                "");
  ExpectRefused(client.Plan(40.0, 20.0, "fastest", &unused), grpc::StatusCode::INVALID_ARGUMENT,
                "distance_slope");  // the message lists what is available
  EXPECT_EQ(client.Plan(40.0, 20.0, "distance_slope", &unused, 1e-6).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);

  // Stale: the map changed since the plan.
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  Survey(client);
  ExpectRefused(client.Execute(lease, plan, 0, nullptr, nullptr), kPre, "stale: the map changed");

  // Stale lease: the holder goes silent, its lease times out, another client takes one.
  client.StopKeepAlive();
  std::this_thread::sleep_for(2500ms);
  test::RoverClient other(server.address());
  v1::LeaseToken other_lease;
  ASSERT_TRUE(other.AcquireLease("second operator", &other_lease).ok());
  EXPECT_EQ(other_lease.epoch(), lease.epoch() + 1);
  other.StartKeepAlive(other_lease, 0.3);  // its lease, too, lapses after 2 s of silence
  Survey(other);
  v1::Plan fresh = PlanAhead(other, 10.0);
  ExpectRefused(client.Approve(lease, fresh, 0, 600), kPre, "stale lease");
  ExpectRefused(client.Execute(lease, fresh, 0, nullptr, nullptr), kPre, "stale lease");
  const grpc::Status approved = other.Approve(other_lease, fresh, 0, 600);
  EXPECT_TRUE(approved.ok()) << approved.error_message();
  other.StopKeepAlive();
}

// What only the wall clock has: a call's deadline and an E-stop pressed while the rover drives
// (on the lockstep clock a segment is driven faster than a person or a timer acts).
TEST(TraverseTest, ADeadlineOrAnEStopWhileDrivingStopsTheRover) {
  RoverProcess server("wall_stops", "time:\n  clock: wall\n  scale: 50\n");
  ASSERT_FALSE(server.address().empty());
  test::RoverClient client(server.address());
  v1::LeaseToken lease;
  ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
  client.StartKeepAlive(lease, 0.3);
  const auto kPre = grpc::StatusCode::FAILED_PRECONDITION;
  v1::Plan plan;
  // A deadline while driving stops the rover.
  plan = PlanAhead(client, 15.0);
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  v1::ExecutionDone done;
  const grpc::Status deadline = client.Execute(lease, plan, 0, &done, nullptr, 0, 0.6);
  EXPECT_EQ(deadline.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  // The rover noticed the deadline too and stopped.
  v1::RoverStatus status;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(client.Status(&status).ok());
    if (status.state() != v1::ROVER_STATE_DRIVING) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_NE(status.state(), v1::ROVER_STATE_DRIVING);
  EXPECT_EQ(status.executing_segment(), -1);
  grpc::ClientContext get_ctx;
  v1::GetPlanRequest get;
  get.set_plan_id(plan.plan_id());
  v1::Plan after;
  ASSERT_TRUE(client.planning->GetPlan(&get_ctx, get, &after).ok());
  EXPECT_EQ(after.segments(0).status(), v1::SEGMENT_STATUS_STOPPED);
  // The client's deadline timer fires first and the server sees the call cancelled at its own
  // deadline: it names the deadline.
  EXPECT_TRUE(Has(after.segments(0).outcome(), "deadline")) << after.segments(0).outcome();

  // E-stop during motion: commanded speed 0 within one control period, latched; the latency is
  // counted from the request's arrival, between two steps, to the step that applied it.
  plan = PlanAhead(client, 15.0);
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  test::TelemetryRecorder telemetry(server.address(), 50.0);
  grpc::Status executed;
  std::thread driver([&] { executed = client.Execute(lease, plan, 0, &done, nullptr); });
  const double odometer0 = status.odometer_m();
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(client.Status(&status).ok());
    if (status.odometer_m() > odometer0 + 1.0) break;
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(status.state(), v1::ROVER_STATE_DRIVING);
  grpc::ClientContext stop_ctx;
  v1::EmergencyStopRequest stop;
  stop.set_by("safety officer");
  stop.set_reason("integration test");
  v1::EmergencyStopResponse stopped;
  ASSERT_TRUE(client.rover->EmergencyStop(&stop_ctx, stop, &stopped).ok());
  const auto stop_wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
  EXPECT_TRUE(stopped.was_driving());
  EXPECT_GT(stopped.control_period_s(), 0.0);
  EXPECT_GT(stopped.applied_after_s(), 0.0);
  EXPECT_LE(stopped.applied_after_s(), stopped.control_period_s() + 1e-9);
  EXPECT_EQ(stopped.v_commanded_mps(), 0.0);
  driver.join();
  EXPECT_EQ(executed.error_code(), grpc::StatusCode::ABORTED) << executed.error_message();
  EXPECT_EQ(done.outcome(), v1::EXECUTION_OUTCOME_EMERGENCY_STOP);
  std::this_thread::sleep_for(300ms);
  telemetry.Stop();
  int after_stop = 0;
  for (const auto& t : telemetry.samples()) {
    if (t.wall_unix_ns() < stop_wall_ns) continue;
    ++after_stop;
    EXPECT_EQ(t.v_commanded_mps(), 0.0);
    EXPECT_TRUE(t.estop_latched());
    EXPECT_EQ(t.state(), v1::ROVER_STATE_E_STOPPED);
  }
  EXPECT_GT(after_stop, 5);
  ASSERT_TRUE(client.Status(&status).ok());
  EXPECT_EQ(status.state(), v1::ROVER_STATE_E_STOPPED);
  EXPECT_EQ(status.estop().by(), "local");  // the caller's identity, not the request's name
  int64_t scan = 0;
  ExpectRefused(client.Scan(&scan), kPre, "E_STOPPED");
  grpc::ClientContext clear_ctx;
  v1::ClearEmergencyStopRequest clear;
  v1::ClearEmergencyStopResponse cleared;
  ExpectRefused(client.rover->ClearEmergencyStop(&clear_ctx, clear, &cleared), kPre,
                "no lease given");
  grpc::ClientContext clear_ctx2;
  *clear.mutable_lease() = lease;
  ASSERT_TRUE(client.rover->ClearEmergencyStop(&clear_ctx2, clear, &cleared).ok());
  EXPECT_NE(cleared.state(), v1::ROVER_STATE_E_STOPPED);
}

// The localisation health policy over gRPC: a localisation older than the configured distance, or
// a last fix whose weakest direction is too uncertain, refuses the approval of new segments with
// FAILED_PRECONDITION naming the reason, and GetStatus and telemetry say so; a fresh fix lifts it.
TEST(TraverseTest, ApprovalWaitsForAFreshLocalisation) {
  const auto kPre = grpc::StatusCode::FAILED_PRECONDITION;
  {
    RoverProcess server("stale_fix", "health_policy:\n  max_distance_since_fix_m: 8\n");
    ASSERT_FALSE(server.address().empty());
    test::RoverClient client(server.address());
    v1::LeaseToken lease;
    ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
    client.StartKeepAlive(lease, 0.5);
    Survey(client);
    v1::RoverStatus status;
    ASSERT_TRUE(client.Status(&status).ok());
    const v1::LocalizationHealth fresh = status.localization_health();
    EXPECT_TRUE(fresh.ok()) << fresh.reason();
    EXPECT_LT(fresh.distance_since_fix_m(), 0.05);
    EXPECT_NEAR(fresh.max_distance_since_fix_m(), 8.0, 1e-12);
    EXPECT_GT(fresh.fix_position_sigma_m(), 0.0);
    v1::Plan plan = PlanAhead(client, 15.0);
    ASSERT_TRUE(client.Approve(lease, plan, 0).ok());
    v1::ExecutionDone done;
    ASSERT_TRUE(client.Execute(lease, plan, 0, &done, nullptr).ok());
    ASSERT_EQ(done.outcome(), v1::EXECUTION_OUTCOME_REACHED) << done.message();
    ASSERT_GT(done.distance_m(), 8.0);

    // 8 m driven without a fix: the status and the telemetry say so, and approval is refused.
    ASSERT_TRUE(client.Status(&status).ok());
    const v1::LocalizationHealth stale = status.localization_health();
    EXPECT_FALSE(stale.ok());
    EXPECT_GT(stale.distance_since_fix_m(), 8.0);
    EXPECT_TRUE(Has(stale.reason(), "max_distance_since_fix_m 8.0 m")) << stale.reason();
    {
      test::TelemetryRecorder telemetry(server.address(), 20.0);
      std::this_thread::sleep_for(300ms);
      telemetry.Stop();
      const std::vector<v1::Telemetry> samples = telemetry.samples();
      ASSERT_FALSE(samples.empty());
      const v1::LocalizationHealth t = samples.back().localization_health();
      EXPECT_FALSE(t.ok());
      EXPECT_EQ(t.reason(), stale.reason());
    }
    plan = PlanAhead(client, 10.0);
    ExpectRefused(client.Approve(lease, plan, 0), kPre, "localisation health: localisation is ");
    ExpectRefused(client.Approve(lease, plan, 0), kPre, "m old (max_distance_since_fix_m 8.0 m)");
    ExpectRefused(client.Approve(lease, plan, 0), kPre, "Localize before approving");

    // A fresh fix lifts the refusal.
    Survey(client);
    ASSERT_TRUE(client.Status(&status).ok());
    EXPECT_TRUE(status.localization_health().ok()) << status.localization_health().reason();
    plan = PlanAhead(client, 10.0);
    const grpc::Status approved = client.Approve(lease, plan, 0);
    EXPECT_TRUE(approved.ok()) << approved.error_message();
    client.StopKeepAlive();
  }
  {
    // A fix whose weakest direction is more uncertain than the policy allows does not count.
    RoverProcess server("uncertain_fix", "health_policy:\n  max_position_sigma_m: 0.01\n");
    ASSERT_FALSE(server.address().empty());
    test::RoverClient client(server.address());
    v1::LeaseToken lease;
    ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
    client.StartKeepAlive(lease, 0.5);
    Survey(client);
    v1::RoverStatus status;
    ASSERT_TRUE(client.Status(&status).ok());
    const v1::LocalizationHealth h = status.localization_health();
    EXPECT_FALSE(h.ok());
    EXPECT_GT(h.fix_position_sigma_m(), 0.01);
    EXPECT_TRUE(Has(h.reason(), "weakest direction has sigma")) << h.reason();
    const v1::Plan plan = PlanAhead(client, 10.0);
    ExpectRefused(client.Approve(lease, plan, 0), kPre, "(max_position_sigma_m 0.010 m)");
    client.StopKeepAlive();
  }
}

TEST(TraverseTest, ADroppedClientWhileDrivingStopsTheRover) {
  RoverProcess server("dropped", "time:\n  clock: wall\n  scale: 20\nlink:\n  timeout_s: 1.0\n");
  ASSERT_FALSE(server.address().empty());
  test::RoverClient client(server.address());
  v1::LeaseToken lease;
  ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
  // 1. The client's call goes away (its connection drops): the rover stops at once.
  v1::Plan plan = PlanAhead(client, 15.0);
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  {
    grpc::ClientContext ctx;
    v1::ExecuteSegmentRequest req;
    *req.mutable_lease() = lease;
    req.set_plan_id(plan.plan_id());
    req.set_segment_index(0);
    req.set_segment_hash(plan.segments(0).hash());
    auto reader = client.guidance->ExecuteSegment(&ctx, req);
    v1::ExecuteSegmentResponse msg;
    ASSERT_TRUE(reader->Read(&msg));  // driving
    ctx.TryCancel();
    while (reader->Read(&msg)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  std::this_thread::sleep_for(300ms);
  v1::RoverStatus status;
  ASSERT_TRUE(client.Status(&status).ok());
  EXPECT_NE(status.state(), v1::ROVER_STATE_DRIVING);
  grpc::ClientContext get_ctx;
  v1::GetPlanRequest get;
  get.set_plan_id(plan.plan_id());
  v1::Plan after;
  ASSERT_TRUE(client.planning->GetPlan(&get_ctx, get, &after).ok());
  EXPECT_EQ(after.segments(0).status(), v1::SEGMENT_STATUS_STOPPED);
  EXPECT_TRUE(Has(after.segments(0).outcome(), "cancelled")) << after.segments(0).outcome();

  // 2. The link goes silent (no keep-alive, no call) with the stream still open: the rover stops
  //    after the link timeout by itself.
  plan = PlanAhead(client, 15.0);
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  v1::ExecutionDone done;
  const auto t0 = std::chrono::steady_clock::now();
  const grpc::Status silent = client.Execute(lease, plan, 0, &done, nullptr);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(silent.error_code(), grpc::StatusCode::ABORTED) << silent.error_message();
  EXPECT_EQ(done.outcome(), v1::EXECUTION_OUTCOME_LINK_LOST) << done.message();
  EXPECT_TRUE(Has(done.message(), "link timeout")) << done.message();
  EXPECT_LT(wall, 3.0);
  EXPECT_GT(done.distance_m(), 0.1);
  EXPECT_LT(done.distance_m(), 15.0);
}

TEST(TraverseTest, ASilentSensorStopsTheRoverInAFault) {
  RoverProcess server("silent", "sim_faults:\n  imu_silent_after_m: 2\n");
  ASSERT_FALSE(server.address().empty());
  test::RoverClient client(server.address());
  v1::LeaseToken lease;
  ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
  client.StartKeepAlive(lease, 0.5);
  Survey(client);
  v1::Plan plan = PlanAhead(client, 15.0);
  ASSERT_TRUE(client.Approve(lease, plan, 0, 600).ok());
  v1::ExecutionDone done;
  const grpc::Status s = client.Execute(lease, plan, 0, &done, nullptr);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::ABORTED) << s.error_message();
  EXPECT_EQ(done.outcome(), v1::EXECUTION_OUTCOME_SENSOR_FAULT) << done.message();
  EXPECT_LT(done.distance_m(), 2.5);
  v1::RoverStatus status;
  ASSERT_TRUE(client.Status(&status).ok());
  EXPECT_EQ(status.state(), v1::ROVER_STATE_FAULT);
  EXPECT_TRUE(Has(status.fault(), "imu")) << status.fault();
  bool imu_timeout = false;
  for (const auto& d : status.drivers()) {
    imu_timeout =
        imu_timeout || (d.name() == "imu" && d.status() == v1::DriverHealth::STATUS_TIMEOUT);
  }
  EXPECT_TRUE(imu_timeout);
  // No motion on stale data.
  v1::Plan replan = PlanAhead(client, 10.0);
  ASSERT_TRUE(client.Approve(lease, replan, 0, 600).ok());
  ExpectRefused(client.Execute(lease, replan, 0, nullptr, nullptr),
                grpc::StatusCode::FAILED_PRECONDITION, "imu");
}

// --scans DIR: the rover's LIDAR replays recorded scans (our PLY with its pose comments, a foreign
// XYZ with its pose from poses.txt) in file-name order, then says it has no more.
TEST(TraverseTest, ReplayedScansFromAFolder) {
  const auto dir = test::TempDir("replay_scans");
  std::vector<size_t> sizes;
  for (int i = 0; i < 2; ++i) {
    Scan s;
    s.grid = {20, 30, -0.2, -0.3, 0.01, 0.01};
    for (int r = 0; r < 20; ++r) {
      for (int c = 0; c < 30 - 5 * i; ++c) {
        s.points_scanner.push_back(DirectionFromAngles(-0.2 + 0.01 * c, -0.3 + 0.01 * r) * 12.0);
        s.row.push_back(r);
        s.col.push_back(c);
      }
    }
    s.T_map_scanner_estimated = MakePose(30.0 + i, 40.0, 1.6, 0, 0, 0);
    sizes.push_back(s.size());
    ASSERT_TRUE(
        io::WriteScan(dir / ("scan_" + std::to_string(i) + (i == 0 ? ".ply" : ".xyz")), s).ok());
  }
  std::ofstream(dir / "poses.txt") << "scan_1.xyz 1 0 0 31  0 1 0 40  0 0 1 1.6  0 0 0 1\n";
  RoverProcess server("replay", "", {"--scans", dir.string()});
  ASSERT_FALSE(server.address().empty());
  test::RoverClient client(server.address());
  v1::LeaseToken lease;
  ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
  client.StartKeepAlive(lease, 1.0);
  for (int i = 0; i < 2; ++i) {
    grpc::ClientContext ctx;
    v1::AcquireScanRequest request;
    *request.mutable_lease() = lease;
    auto reader = client.mapping->AcquireScan(&ctx, request);
    v1::AcquireScanResponse msg;
    v1::ScanAcquired done;
    while (reader->Read(&msg)) {
      if (msg.has_done()) done = msg.done();
    }
    ASSERT_TRUE(reader->Finish().ok());
    EXPECT_EQ(done.stats().points(), static_cast<int64_t>(sizes[static_cast<size_t>(i)]));
    EXPECT_NEAR(done.stats().t_map_scanner_estimated().translation_m().x(), 30.0 + i, 1e-9);
    EXPECT_TRUE(Has(done.stats().source(), i == 0 ? "scan_0.ply" : "scan_1.xyz"))
        << done.stats().source();
  }
  int64_t scan = 0;
  ExpectRefused(client.Scan(&scan), grpc::StatusCode::OUT_OF_RANGE, "all 2 scans replayed");
  v1::RoverStatus status;
  ASSERT_TRUE(client.Status(&status).ok());
  bool replay = false;
  for (const auto& d : status.drivers()) replay = replay || Has(d.device(), "replay");
  EXPECT_TRUE(replay);
}

// The real-device compass driver end to end: rover_server reads NMEA-0183 HDT sentences from a
// pseudo-terminal the test drives; when the "device" falls silent the rover goes to FAULT naming
// the compass (no motion on stale data), and back when it speaks again.
TEST(TraverseTest, ASerialCompassThatFallsSilentIsAFault) {
  int master = -1, slave = -1;
  char name[256];
  termios raw{};
  cfmakeraw(&raw);
  ASSERT_EQ(openpty(&master, &slave, name, &raw, nullptr), 0);
  std::atomic<bool> speaking{true}, running{true};
  std::thread device([&] {
    int n = 0;
    while (running.load()) {
      if (speaking.load()) {
        // Heading 90 deg (east): the simulated rover starts facing map x.
        const char* s = (n++ % 2 == 0) ? "$HEHDT,90.0,T*16\r\n" : "$HEHDT,90.1,T*17\r\n";
        ASSERT_EQ(write(master, s, std::strlen(s)), static_cast<ssize_t>(std::strlen(s)));
      }
      std::this_thread::sleep_for(100ms);
    }
  });
  {
    RoverProcess server(
        "serial_compass",
        std::string("time:\n  clock: wall\ncompass:\n  device: ") + name + "\n  timeout_s: 0.5\n");
    ASSERT_FALSE(server.address().empty());
    test::RoverClient client(server.address());
    v1::LeaseToken lease;
    ASSERT_TRUE(client.AcquireLease("operator", &lease).ok());
    v1::RoverStatus status;
    auto wait_for = [&](auto pred) {
      for (int i = 0; i < 200; ++i) {
        EXPECT_TRUE(client.Status(&status).ok());
        if (pred()) return true;
        std::this_thread::sleep_for(25ms);
      }
      return false;
    };
    auto compass = [&] {
      for (const auto& d : status.drivers()) {
        if (d.name() == "compass") return d;
      }
      return v1::DriverHealth();
    };
    ASSERT_TRUE(wait_for([&] { return compass().status() == v1::DriverHealth::STATUS_OK; }))
        << compass().DebugString();
    EXPECT_TRUE(Has(compass().device(), name)) << compass().device();
    EXPECT_GT(compass().good_frames(), 0);
    EXPECT_EQ(compass().bad_frames(), 0);
    EXPECT_NE(status.state(), v1::ROVER_STATE_FAULT);
    speaking = false;
    ASSERT_TRUE(wait_for([&] { return status.state() == v1::ROVER_STATE_FAULT; }));
    EXPECT_EQ(compass().status(), v1::DriverHealth::STATUS_TIMEOUT);
    EXPECT_TRUE(Has(status.fault(), "compass")) << status.fault();
    int64_t scan = 0;
    ExpectRefused(client.Scan(&scan), grpc::StatusCode::FAILED_PRECONDITION, "FAULT");
    speaking = true;
    ASSERT_TRUE(wait_for([&] { return status.state() != v1::ROVER_STATE_FAULT; }))
        << status.fault();
  }
  running = false;
  device.join();
  close(master);
  close(slave);
}

}  // namespace
}  // namespace terramesh
