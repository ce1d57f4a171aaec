// Schema version 3 (docs/archive.md): missions, meshes, maps, plans, approvals, executions,
// telemetry, events and notes round trip; foreign keys refuse orphans; request ids make inserts
// idempotent; the operator's queries return what a brute-force filter over the inserted rows
// returns; a version-2 archive migrates.
#include <sys/stat.h>
#include <unistd.h>

#include <sqlite3.h>
#include <filesystem>
#include <fstream>

#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "db/archive.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::db {
namespace {

Archive OpenOrDie(const std::string& path, const ArchiveOptions& options = {}) {
  auto archive = Archive::Open(path, options);
  EXPECT_TRUE(archive.ok()) << archive.error().ToString();
  return std::move(archive).value();
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

MissionRecord SomeMission(const std::string& hash) {
  MissionRecord m;
  m.name = "demo";
  m.mission_file = "name: demo\ngoals: [{x_m: 100, y_m: 80}]\n";
  m.file_hash = hash;
  m.uid = "uid-" + hash;
  m.server = "127.0.0.1:50051";
  m.started_at = FromUnixNanos(1'000'000'000);
  m.goals = {{0, 60.0, 40.0, 1.5, std::nullopt}, {1, 100.0, 80.0, 1.0, std::nullopt}};
  return m;
}

Scan SmallScan(double x_m) {
  Scan scan;
  scan.grid = {4, 4, -0.1, -0.1, 0.05, 0.05};
  scan.points_scanner = {{1, 2, 3}, {4, 5, 6}};
  scan.row = {0, 3};
  scan.col = {1, 2};
  scan.T_map_scanner_estimated = MakePose2D(x_m, 2.0 * x_m, 0.3, 1.5);
  scan.source = "sim";
  return scan;
}

TriangleMesh RandomMesh(uint32_t seed, int n, bool with_source) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  TriangleMesh mesh;
  for (int i = 0; i < n; ++i) mesh.vertices.emplace_back(u(rng), u(rng), u(rng) * 0.1);
  std::uniform_int_distribution<int32_t> v(0, n - 1);
  for (int f = 0; f < 2 * n; ++f) {
    Face face{v(rng), v(rng), v(rng)};
    mesh.faces.push_back(face);
    if (with_source) mesh.face_source.push_back(f % 3);
  }
  return mesh;
}

PlanRecord SomePlan(int64_t mission_id, const std::string& request_id) {
  PlanRecord p;
  p.mission_id = mission_id;
  p.rover_plan_id = 4;
  p.request_id = request_id;
  p.created_at = FromUnixNanos(2'000'000'000);
  p.cost_function = "distance_slope";
  p.cost_parameters = {{"slope_weight", 2.5}, {"max_slope_rad", 0.35}};
  p.start_map = {15.0, 5.0, 1.25};
  p.goal_map = {80.0, 100.0, 3.5};
  p.length_m = 120.5;
  p.cost = 250.25;
  p.map_version = 3;
  for (int32_t i = 0; i < 3; ++i) {
    PlanSegment s;
    s.index = i;
    for (int k = 0; k <= 4; ++k) {
      s.waypoints_map.emplace_back(15.0 + 20.0 * i + 5.0 * k, 5.0 + 30.0 * i + 7.5 * k, 0.1 * k);
    }
    s.length_m = 25.0 + i;
    s.max_slope_rad = 0.1 * (i + 1);
    s.cost = 50.0 + i;
    s.segment_hash = "hash" + std::to_string(i);
    p.segments.push_back(s);
  }
  return p;
}

TEST(RecordsTest, MissionRoundTripAndLifecycle) {
  Archive archive = OpenOrDie(":memory:");
  auto id = archive.AddMission(SomeMission("abc"));
  ASSERT_TRUE(id.ok()) << id.error().ToString();
  auto back = archive.GetMission(*id);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->name, "demo");
  EXPECT_EQ(back->mission_file, SomeMission("abc").mission_file);
  EXPECT_EQ(back->server, "127.0.0.1:50051");
  EXPECT_EQ(back->uid, "uid-abc");
  EXPECT_EQ(back->status, MissionStatus::kRunning);
  EXPECT_FALSE(back->ended_at.has_value());
  ASSERT_EQ(back->goals.size(), 2u);
  EXPECT_EQ(back->goals[1].x_m, 100.0);
  EXPECT_EQ(back->goals[0].tolerance_m, 1.5);

  // The running mission is found by its file hash, and only while running.
  auto found = archive.FindRunningMission("abc");
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->id, *id);
  EXPECT_EQ(archive.FindRunningMission("other").error().code, ErrorCode::kNotFound);

  ASSERT_TRUE(archive.MarkGoalReached(*id, 0, FromUnixNanos(5)).ok());
  ASSERT_TRUE(archive.MarkGoalReached(*id, 0, FromUnixNanos(9)).ok());  // first time is kept
  ASSERT_TRUE(
      archive.EndMission(*id, MissionStatus::kFailed, "segment limit 3 reached", FromUnixNanos(77))
          .ok());
  back = archive.GetMission(*id);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(ToUnixNanos(*back->goals[0].reached_at), 5);
  EXPECT_FALSE(back->goals[1].reached_at.has_value());
  EXPECT_EQ(back->status, MissionStatus::kFailed);
  EXPECT_EQ(back->outcome, "segment limit 3 reached");
  EXPECT_EQ(ToUnixNanos(*back->ended_at), 77);
  EXPECT_EQ(archive.FindRunningMission("abc").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(archive.EndMission(999, MissionStatus::kAborted, "", Now()).error().code,
            ErrorCode::kNotFound);

  auto second = archive.AddMission(SomeMission("abc"));
  ASSERT_TRUE(second.ok());
  auto all = archive.ListMissions();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[1].id, *second);
  EXPECT_EQ(archive.FindRunningMission("abc")->id, *second);

  // A goal with a non-positive tolerance violates the schema's CHECK: nothing is stored.
  MissionRecord bad = SomeMission("bad");
  bad.goals[1].tolerance_m = 0.0;
  auto refused = archive.AddMission(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_EQ(archive.ListMissions()->size(), 2u);
}

TEST(RecordsTest, ScansOfAMissionAndScanRequestIds) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t m1 = *archive.AddMission(SomeMission("a"));
  const int64_t m2 = *archive.AddMission(SomeMission("b"));
  ScanOrigin o;
  o.origin = "rover";
  o.mission_id = m1;
  o.request_id = "m1-scan-1";
  auto s1 = archive.AddScan(SmallScan(1.0), o);
  ASSERT_TRUE(s1.ok()) << s1.error().ToString();
  // The same request again: the same id, no second row.
  auto again = archive.AddScan(SmallScan(1.0), o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, *s1);
  EXPECT_EQ(*archive.ScanCount(), 1);
  o.request_id = "m1-scan-2";
  ASSERT_TRUE(archive.AddScan(SmallScan(2.0), o).ok());
  o.mission_id = m2;
  o.request_id = "";
  ASSERT_TRUE(archive.AddScan(SmallScan(3.0), o).ok());
  ASSERT_TRUE(archive.AddScan(SmallScan(4.0), ScanOrigin{}).ok());  // no mission
  auto of1 = archive.ListScans(m1);
  ASSERT_TRUE(of1.ok());
  ASSERT_EQ(of1->size(), 2u);
  EXPECT_EQ((*of1)[0].origin.request_id, "m1-scan-1");
  EXPECT_EQ((*of1)[1].stats.T_map_scanner_estimated.translation().x(), 2.0);
  EXPECT_EQ(archive.ListScans(m2)->size(), 1u);
  EXPECT_EQ(archive.ListScans()->size(), 4u);
  EXPECT_EQ(archive.ListScans()->back().origin.mission_id, -1);
  EXPECT_EQ(*archive.FindByRequestId("scans", "m1-scan-2"), (*of1)[1].archive_id);
  EXPECT_EQ(*archive.FindByRequestId("scans", "nope"), -1);
  // A scan for a mission that does not exist is refused by the foreign key.
  o.mission_id = 12345;
  auto orphan = archive.AddScan(SmallScan(5.0), o);
  ASSERT_FALSE(orphan.ok());
  EXPECT_NE(orphan.error().message.find("FOREIGN KEY"), std::string::npos)
      << orphan.error().message;
  EXPECT_EQ(*archive.ScanCount(), 4);
}

TEST(RecordsTest, MeshRoundTripIsBitIdentical) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  const int64_t scan = *archive.AddScan(SmallScan(1.0), ScanOrigin{});
  for (bool with_source : {true, false}) {
    MeshRecord m;
    m.mission_id = mission;
    m.scan_id = scan;
    m.rover_mesh_id = 8;
    m.request_id = with_source ? "mesh-a" : "";
    m.created_at = FromUnixNanos(123);
    m.frame = "scanner";
    m.T_map_mesh = MakePose(1.0 / 3.0, 2.0, 3.0, 0.01, -0.02, 1.0 / 7.0);
    m.mesh = RandomMesh(with_source ? 1 : 2, 500, with_source);
    m.compute_s = 0.125;
    auto id = archive.AddMesh(m);
    ASSERT_TRUE(id.ok()) << id.error().ToString();
    auto back = archive.LoadMesh(*id);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_EQ(back->mission_id, mission);
    EXPECT_EQ(back->scan_id, scan);
    EXPECT_EQ(back->rover_mesh_id, 8);
    EXPECT_EQ(back->request_id, m.request_id);
    EXPECT_EQ(back->frame, "scanner");
    EXPECT_EQ(back->T_map_mesh.matrix(), m.T_map_mesh.matrix());
    EXPECT_EQ(back->compute_s, 0.125);
    ASSERT_EQ(back->mesh.vertices.size(), m.mesh.vertices.size());
    for (size_t i = 0; i < m.mesh.vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(SameBits(back->mesh.vertices[i][k], m.mesh.vertices[i][k]));
      }
    }
    EXPECT_EQ(back->mesh.faces, m.mesh.faces);
    EXPECT_EQ(back->mesh.face_source, m.mesh.face_source);
  }
  MeshRecord dup;
  dup.request_id = "mesh-a";
  dup.mesh = RandomMesh(3, 10, false);
  EXPECT_EQ(*archive.AddMesh(dup), 1);
  auto list = archive.ListMeshes(mission);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].vertices, 500);
  EXPECT_EQ((*list)[0].faces, 1000);
  EXPECT_TRUE((*list)[0].record.mesh.faces.empty());

  MeshRecord bad;
  bad.mesh = RandomMesh(4, 10, false);
  bad.mesh.faces[3][1] = 10;  // past the last vertex
  auto refused = archive.AddMesh(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  bad.mesh = RandomMesh(4, 10, false);
  bad.frame = "body";
  EXPECT_NE(archive.AddMesh(bad).error().message.find("'body'"), std::string::npos);
  EXPECT_EQ(archive.ListMeshes()->size(), 2u);
  EXPECT_EQ(archive.LoadMesh(99).error().code, ErrorCode::kNotFound);
  ASSERT_TRUE(archive.database().Exec("UPDATE meshes SET face_vertices = x'00' WHERE id = 2").ok());
  auto damaged = archive.LoadMesh(2);
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.error().code, ErrorCode::kDataLoss);
  EXPECT_NE(damaged.error().message.find("face_vertices"), std::string::npos);
}

TEST(RecordsTest, MapsHoldScanTransforms) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  const int64_t s1 = *archive.AddScan(SmallScan(1.0), ScanOrigin{});
  const int64_t s2 = *archive.AddScan(SmallScan(2.0), ScanOrigin{});
  MapRecord map;
  map.mission_id = mission;
  map.rover_map_version = 2;
  map.created_at = FromUnixNanos(10);
  map.scans = {{s1, MakePose2D(1, 2, 0.5, 1.5)}, {s2, MakePose2D(20.0 / 3.0, 4, -0.25, 1.5)}};
  auto id = archive.AddMap(map);
  ASSERT_TRUE(id.ok()) << id.error().ToString();
  map.rover_map_version = 3;
  map.scans.pop_back();
  ASSERT_TRUE(archive.AddMap(map).ok());
  auto latest = archive.LatestMap(mission);
  ASSERT_TRUE(latest.ok());
  EXPECT_EQ(latest->rover_map_version, 3);
  EXPECT_EQ(latest->scans.size(), 1u);
  auto first = archive.GetMap(*id);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->scans.size(), 2u);
  EXPECT_EQ(first->scans[1].scan_id, s2);
  EXPECT_EQ(first->scans[1].T_map_scanner.matrix(), MakePose2D(20.0 / 3.0, 4, -0.25, 1.5).matrix());
  // A transform of a scan the archive does not hold: refused, and the map with it.
  map.scans = {{s1, Pose3::Identity()}, {77, Pose3::Identity()}};
  EXPECT_FALSE(archive.AddMap(map).ok());
  EXPECT_EQ(*archive.database().QueryInt("SELECT COUNT(*) FROM maps"), 2);
  EXPECT_EQ(archive.LatestMap(mission + 1).error().code, ErrorCode::kNotFound);
}

TEST(RecordsTest, PlansApprovalsAndExecutions) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  const PlanRecord plan = SomePlan(mission, "plan-1");
  auto id = archive.AddPlan(plan);
  ASSERT_TRUE(id.ok()) << id.error().ToString();
  EXPECT_EQ(*archive.AddPlan(plan), *id);  // the same request: no second plan
  auto back = archive.GetPlan(*id);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->cost_function, "distance_slope");
  EXPECT_EQ(back->cost_parameters, plan.cost_parameters);  // in the order given
  EXPECT_EQ(back->start_map, plan.start_map);
  EXPECT_EQ(back->goal_map, plan.goal_map);
  EXPECT_EQ(back->map_version, 3);
  EXPECT_EQ(back->rover_plan_id, 4);
  ASSERT_EQ(back->segments.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back->segments[i].waypoints_map, plan.segments[i].waypoints_map);
    EXPECT_EQ(back->segments[i].segment_hash, plan.segments[i].segment_hash);
    EXPECT_EQ(back->segments[i].max_slope_rad, plan.segments[i].max_slope_rad);
  }
  const int64_t other_mission = *archive.AddMission(SomeMission("b"));
  ASSERT_TRUE(archive.AddPlan(SomePlan(other_mission, "plan-2")).ok());
  EXPECT_EQ(archive.ListPlans(mission)->size(), 1u);
  EXPECT_EQ(archive.ListPlans()->size(), 2u);

  PlanRecord bad = SomePlan(mission, "");
  bad.segments[1].index = 5;
  EXPECT_EQ(archive.AddPlan(bad).error().code, ErrorCode::kInvalidArgument);
  bad = SomePlan(mission, "");
  bad.segments[2].waypoints_map[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(archive.AddPlan(bad).error().message.find("non-finite"), std::string::npos);

  ApprovalRecord a;
  a.plan_id = *id;
  a.segment_index = 0;
  a.operator_name = "ada";
  a.policy = "ask";
  a.decided_at = FromUnixNanos(3'000);
  a.segment_hash = "hash0";
  a.request_id = "approve-0";
  auto approval = archive.AddApproval(a);
  ASSERT_TRUE(approval.ok()) << approval.error().ToString();
  EXPECT_EQ(*archive.AddApproval(a), *approval);
  a.request_id = "";
  a.segment_index = 1;
  a.decision = Decision::kRejected;
  a.reason = "slope 0.2 rad over the limit";
  ASSERT_TRUE(archive.AddApproval(a).ok());
  // A decision on a segment the plan does not have: the foreign key refuses it.
  a.segment_index = 7;
  auto orphan = archive.AddApproval(a);
  ASSERT_FALSE(orphan.ok());
  EXPECT_EQ(orphan.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(orphan.error().message.find("segment 7"), std::string::npos);
  auto approvals = archive.ListApprovals(*id);
  ASSERT_TRUE(approvals.ok());
  ASSERT_EQ(approvals->size(), 2u);
  EXPECT_EQ((*approvals)[0].decision, Decision::kApproved);
  EXPECT_EQ((*approvals)[0].operator_name, "ada");
  EXPECT_EQ((*approvals)[1].decision, Decision::kRejected);
  EXPECT_EQ((*approvals)[1].reason, "slope 0.2 rad over the limit");

  ExecutionRecord e;
  e.plan_id = *id;
  e.segment_index = 0;
  e.request_id = "exec-0";
  e.started_at = FromUnixNanos(4'000);
  auto exec = archive.AddExecution(e);
  ASSERT_TRUE(exec.ok()) << exec.error().ToString();
  EXPECT_EQ(*archive.AddExecution(e), *exec);
  e.id = *exec;
  e.ended_at = FromUnixNanos(9'000);
  e.outcome = "reached";
  e.distance_m = 25.5;
  e.T_map_base_estimated_end = MakePose2D(40, 35, 1.0);
  e.T_map_base_true_end = MakePose2D(40.1, 35.05, 1.01);
  ASSERT_TRUE(archive.FinishExecution(e).ok());
  auto executions = archive.ListExecutions(mission);
  ASSERT_TRUE(executions.ok());
  ASSERT_EQ(executions->size(), 1u);
  EXPECT_EQ((*executions)[0].outcome, "reached");
  EXPECT_EQ((*executions)[0].distance_m, 25.5);
  EXPECT_EQ((*executions)[0].T_map_base_true_end->matrix(), e.T_map_base_true_end->matrix());
  EXPECT_EQ(ToUnixNanos(*(*executions)[0].ended_at), 9'000);
  e.id = 999;
  EXPECT_EQ(archive.FinishExecution(e).error().code, ErrorCode::kNotFound);
  EXPECT_TRUE(archive.ListExecutions(other_mission)->empty());
}

std::vector<TelemetrySample> Samples(int n, int64_t t0_ns, int64_t dt_ns, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<TelemetrySample> out;
  for (int i = 0; i < n; ++i) {
    TelemetrySample t;
    t.stamp = FromUnixNanos(t0_ns + i * dt_ns);
    t.state = i % 2 == 0 ? "DRIVING" : "IDLE";
    t.T_map_base_estimated =
        MakePose(10 * u(rng), 10 * u(rng), u(rng), 0.1 * u(rng), 0.1 * u(rng), 3.0 * u(rng));
    if (i % 3 != 0) t.T_map_base_true = MakePose(u(rng), u(rng), u(rng), 0, 0, u(rng));
    t.speed_mps = 0.1 + 0.01 * i;
    t.yaw_rate_radps = u(rng);
    t.cross_track_error_m = u(rng);
    t.heading_error_rad = u(rng);
    t.position_sigma_m = 0.01 * i;
    out.push_back(t);
  }
  return out;
}

TEST(RecordsTest, TelemetryBatchesQueriesAndDuplicates) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  const int64_t other = *archive.AddMission(SomeMission("b"));
  const auto samples = Samples(1000, 1'000'000'000, 20'000'000, 5);  // 50 Hz for 20 s
  auto first = archive.AddTelemetry(mission, samples);
  ASSERT_TRUE(first.ok()) << first.error().ToString();
  EXPECT_EQ(first->inserted, 1000);
  EXPECT_EQ(first->duplicates, 0);
  ASSERT_TRUE(archive.AddTelemetry(other, Samples(10, 1'000'000'000, 20'000'000, 6)).ok());
  // A resent overlap (the last 100 again and 50 new): only the new ones are stored.
  auto overlap = Samples(1050, 1'000'000'000, 20'000'000, 5);
  overlap.erase(overlap.begin(), overlap.begin() + 900);
  auto second = archive.AddTelemetry(mission, overlap);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->inserted, 50);
  EXPECT_EQ(second->duplicates, 100);
  EXPECT_EQ(*archive.TelemetryCount(mission), 1050);

  // Between two times: what a brute-force filter of the inserted samples gives.
  const auto all = Samples(1050, 1'000'000'000, 20'000'000, 5);
  const Time from = FromUnixNanos(int64_t{1'000'000'000} + 123 * int64_t{20'000'000} - 1);
  const Time to = FromUnixNanos(int64_t{1'000'000'000} + 456 * int64_t{20'000'000});
  auto window = archive.TelemetryBetween(mission, from, to);
  ASSERT_TRUE(window.ok());
  std::vector<const TelemetrySample*> expected;
  for (const auto& t : all) {
    if (t.stamp >= from && t.stamp <= to) expected.push_back(&t);
  }
  ASSERT_EQ(window->size(), expected.size());
  ASSERT_EQ(window->size(), 334u);
  for (size_t i = 0; i < expected.size(); ++i) {
    const TelemetrySample& a = (*window)[i];
    const TelemetrySample& b = *expected[i];
    EXPECT_EQ(a.stamp, b.stamp);
    EXPECT_EQ(a.state, b.state);
    EXPECT_LT((a.T_map_base_estimated.matrix() - b.T_map_base_estimated.matrix()).norm(), 1e-12);
    ASSERT_EQ(a.T_map_base_true.has_value(), b.T_map_base_true.has_value()) << i;
    if (a.T_map_base_true) {
      EXPECT_LT((a.T_map_base_true->matrix() - b.T_map_base_true->matrix()).norm(), 1e-12);
    }
    EXPECT_EQ(a.speed_mps, b.speed_mps);
    EXPECT_EQ(a.position_sigma_m, b.position_sigma_m);
  }
  EXPECT_TRUE(archive.TelemetryBetween(mission, to, from)->empty());
  // A restarted rover server's clock starts again: the same stamps in a new session are new rows.
  auto restarted = Samples(20, 1'000'000'000, 20'000'000, 8);
  for (auto& t : restarted) t.rover_session = 1;
  auto third = archive.AddTelemetry(mission, restarted);
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->inserted, 20);
  EXPECT_EQ(third->duplicates, 0);
  auto both = archive.TelemetryBetween(mission, FromUnixNanos(1'000'000'000),
                                       FromUnixNanos(1'000'000'000 + 19 * 20'000'000));
  ASSERT_TRUE(both.ok());
  ASSERT_EQ(both->size(), 40u);
  EXPECT_EQ((*both)[19].rover_session, 0);
  EXPECT_EQ((*both)[20].rover_session, 1);
  EXPECT_EQ((*both)[20].speed_mps, restarted[0].speed_mps);
  // Telemetry of a mission that does not exist fails whole (foreign key), storing nothing.
  auto orphan = archive.AddTelemetry(mission + 100, Samples(5, 0, 1, 1));
  ASSERT_FALSE(orphan.ok());
  EXPECT_EQ(*archive.database().QueryInt("SELECT COUNT(*) FROM telemetry"), 1080);
}

TEST(RecordsTest, EventsAndNotes) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  EventRecord e{-1, mission, FromUnixNanos(5), "link", "lost the rover; reconnecting", "ev-1"};
  const int64_t id = *archive.AddEvent(e);
  EXPECT_EQ(*archive.AddEvent(e), id);
  e.request_id = "";
  e.kind = "resume";
  ASSERT_TRUE(archive.AddEvent(e).ok());
  ASSERT_TRUE(archive.AddEvent(e).ok());  // no request id: stored each time
  auto events = archive.ListEvents(mission);
  ASSERT_TRUE(events.ok());
  ASSERT_EQ(events->size(), 3u);
  EXPECT_EQ((*events)[0].message, "lost the rover; reconnecting");
  EXPECT_EQ((*events)[2].kind, "resume");

  // A batch: the request id already stored and the repeated one are skipped.
  const std::vector<EventRecord> batch = {
      {-1, mission, FromUnixNanos(8), "rover.state", "a", "r1"},
      {-1, mission, FromUnixNanos(9), "rover.state", "b", "ev-1"},
      {-1, mission, FromUnixNanos(9), "rover.state", "c", "r1"},
      {-1, mission, FromUnixNanos(9), "rover.state", "d", ""}};
  auto added = archive.AddEvents(batch);
  ASSERT_TRUE(added.ok()) << added.error().ToString();
  EXPECT_EQ(*added, 2);
  ASSERT_EQ(archive.ListEvents(mission)->size(), 5u);
  EXPECT_EQ(archive.ListEvents(mission)->at(3).message, "a");
  EXPECT_EQ(archive.ListEvents(mission)->at(4).message, "d");

  ASSERT_TRUE(archive.AddNote({-1, mission, FromUnixNanos(6), "ada", "dust on the lens"}).ok());
  ASSERT_TRUE(archive.AddNote({-1, -1, FromUnixNanos(7), "bob", "shift change"}).ok());
  EXPECT_EQ(archive.AddNote({-1, mission, FromUnixNanos(8), "ada", ""}).error().code,
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(archive.ListNotes(mission)->size(), 1u);
  EXPECT_EQ(archive.ListNotes(mission)->front().text, "dust on the lens");
  EXPECT_EQ(archive.ListNotes(-1)->size(), 2u);
}

TEST(RecordsTest, PlannedVersusDrivenOfATraverse) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  ScanOrigin o;
  o.mission_id = mission;
  ASSERT_TRUE(archive.AddScan(SmallScan(1.0), o).ok());
  ASSERT_TRUE(archive.AddScan(SmallScan(30.0), o).ok());
  const int64_t plan1 = *archive.AddPlan(SomePlan(mission, "p1"));
  const int64_t plan2 = *archive.AddPlan(SomePlan(mission, "p2"));
  // Segment 0 of the first plan, then (after a replan) segment 0 then 1 of the second.
  for (auto [plan, seg] : {std::pair{plan1, 0}, std::pair{plan2, 0}, std::pair{plan2, 1}}) {
    ExecutionRecord e;
    e.plan_id = plan;
    e.segment_index = seg;
    e.started_at = FromUnixNanos(1);
    e.outcome = "reached";
    ASSERT_TRUE(archive.AddExecution(e).ok());
  }
  ASSERT_TRUE(archive.AddTelemetry(mission, Samples(30, 100, 10, 9)).ok());
  auto path = archive.PlannedVersusDriven(mission);
  ASSERT_TRUE(path.ok()) << path.error().ToString();
  ASSERT_EQ(path->segments.size(), 3u);
  EXPECT_EQ(path->segments[0].plan_id, plan1);
  EXPECT_EQ(path->segments[1].plan_id, plan2);
  EXPECT_EQ(path->segments[2].planned.index, 1);
  EXPECT_EQ(path->segments[2].planned.waypoints_map,
            SomePlan(mission, "").segments[1].waypoints_map);
  ASSERT_EQ(path->driven_estimated.size(), 30u);
  EXPECT_EQ(path->driven_true.size(), 20u);  // every third sample has no truth
  const auto samples = Samples(30, 100, 10, 9);
  EXPECT_LT((path->driven_estimated[7] - samples[7].T_map_base_estimated.translation()).norm(),
            1e-12);
  ASSERT_EQ(path->scan_positions.size(), 2u);
  EXPECT_EQ(path->scan_positions[1].x(), 30.0);
}

TEST(RecordsTest, ReadOnlyArchiveRefusesWritesClearly) {
  const auto dir = test::TempDir("records_read_only");
  const std::string path = (dir / "a.db").string();
  { ASSERT_TRUE(OpenOrDie(path).AddMission(SomeMission("a")).ok()); }
  ArchiveOptions read_only;
  read_only.read_only = true;
  Archive archive = OpenOrDie(path, read_only);
  EXPECT_TRUE(archive.read_only());
  EXPECT_EQ(archive.ListMissions()->size(), 1u);
  auto refused = archive.AddEvent({-1, 1, Now(), "x", "y", ""});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(refused.error().message.find("opened read-only"), std::string::npos);
  EXPECT_NE(refused.error().message.find(path), std::string::npos);
}

TEST(RecordsTest, MigratesAVersion2Archive) {
  const auto dir = test::TempDir("records_migrate");
  const std::string path = (dir / "v2.db").string();
  {
    ArchiveOptions v2;
    v2.target_schema_version = 2;
    Archive archive = OpenOrDie(path, v2);
    EXPECT_EQ(archive.schema_version(), 2);
    // A version-2 build could store scans; this one refuses to write below its own version.
    auto refused = archive.AddScan(SmallScan(1.0), ScanOrigin{});
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().message.find("schema version 2"), std::string::npos);
    // A scan as a version-2 build wrote it (no mission_id or request_id column yet).
    const double pose[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1};
    auto insert = archive.database().Prepare(
        "INSERT INTO scans (id, stamp_unix_ns, source, points, grid_rows, grid_cols, "
        "azimuth_min_rad, elevation_min_rad, azimuth_step_rad, elevation_step_rad, "
        "acquisition_duration_s, t_map_scanner_estimated, archived_unix_ns, origin, "
        "rover_scan_id, points_crc32) VALUES (1, 42, 'sim', 0, 4, 4, -0.1, -0.1, 0.05, 0.05, "
        "0.0, ?, 0, 'old-rover', 3, 99)");
    ASSERT_TRUE(insert.ok()) << insert.error().ToString();
    ASSERT_TRUE(
        insert->BindBlob(1, {reinterpret_cast<const unsigned char*>(pose), sizeof pose}).ok());
    ASSERT_TRUE(insert->Step().ok());
    ASSERT_TRUE(archive.database()
                    .Exec("INSERT INTO scan_points (scan_id, xyz_m, row_col) VALUES (1, x'', x'')")
                    .ok());
    EXPECT_FALSE(archive.database().Exec("SELECT * FROM missions").ok());
  }
  Archive archive = OpenOrDie(path);
  EXPECT_EQ(archive.opened_at_version(), 2);
  EXPECT_EQ(archive.schema_version(), kArchiveSchemaVersion);
  auto old = archive.GetScan(1);
  ASSERT_TRUE(old.ok()) << old.error().ToString();
  EXPECT_EQ(old->origin.origin, "old-rover");
  EXPECT_EQ(old->origin.rover_scan_id, 3);
  EXPECT_EQ(old->origin.mission_id, -1);
  EXPECT_EQ(old->origin.request_id, "");
  EXPECT_EQ(old->stats.points_crc32, 99u);
  ASSERT_TRUE(archive.LoadScan(1).ok());
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  ASSERT_TRUE(archive.AddTelemetry(mission, Samples(3, 0, 1, 1)).ok());
  EXPECT_EQ(*archive.database().QueryInt("SELECT COUNT(*) FROM schema_version"),
            kArchiveSchemaVersion);
  EXPECT_TRUE(archive.IntegrityCheck().ok());
}

TEST(RecordsTest, AuditRecordsRoundTripOnceEach) {
  Archive archive = OpenOrDie(":memory:");
  const int64_t mission = *archive.AddMission(SomeMission("a"));
  std::vector<AuditRecord> records;
  for (int i = 1; i <= 3; ++i) {
    AuditRecord r;
    r.mission_id = i == 3 ? -1 : mission;
    r.origin = "127.0.0.1:50051";
    r.rover_sequence = i;
    r.rover_stamp = FromUnixNanos(1000 * i);
    r.unix_ns = 1700000000000000000 + i;
    r.principal = i == 2 ? "" : "alice";
    r.role = i == 2 ? "" : "operator";
    r.auth_method = i == 2 ? "" : "certificate";
    r.peer = "ipv4:127.0.0.1:4242";
    r.method = "terramesh.v1.Planning.PlanPath";
    r.request_id = "id-" + std::to_string(i);
    r.request_sha256 = std::string(64, 'a');
    r.code = i == 2 ? "UNAUTHENTICATED" : "OK";
    r.message = i == 2 ? "no client certificate" : "";
    records.push_back(r);
  }
  ASSERT_EQ(*archive.AddAudit(records), 3);
  // Copied again (a resumed runner): nothing new.
  ASSERT_EQ(*archive.AddAudit(records), 0);
  auto all = archive.ListAudit();
  ASSERT_TRUE(all.ok()) << all.error().ToString();
  ASSERT_EQ(all->size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ((*all)[i].rover_sequence, records[i].rover_sequence);
    EXPECT_EQ((*all)[i].principal, records[i].principal);
    EXPECT_EQ((*all)[i].code, records[i].code);
    EXPECT_EQ((*all)[i].message, records[i].message);
    EXPECT_EQ((*all)[i].rover_stamp, records[i].rover_stamp);
    EXPECT_EQ((*all)[i].unix_ns, records[i].unix_ns);
  }
  EXPECT_EQ(archive.ListAudit(mission)->size(), 2u);
}

TEST(RecordsTest, AnArchiveIsCreatedOwnerOnlyAndOnlyRegularFilesAreOpened) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tm_records_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "new.db").string();
  std::filesystem::remove(path);
  { Archive archive = OpenOrDie(path); }
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  // A FIFO is refused at once (opening it would block), a device never written.
  const std::string fifo = (dir / "fifo.db").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto on_fifo = Archive::Open(fifo);
  ASSERT_FALSE(on_fifo.ok());
  EXPECT_NE(on_fifo.error().message.find("not a regular file"), std::string::npos)
      << on_fifo.error().message;
  // An empty file is not an archive to a reader, and stays empty.
  const std::string empty = (dir / "empty.db").string();
  { std::ofstream touch(empty); }
  ArchiveOptions read_only;
  read_only.read_only = true;
  auto on_empty = Archive::Open(empty, read_only);
  ASSERT_FALSE(on_empty.ok());
  EXPECT_NE(on_empty.error().message.find("an empty file"), std::string::npos)
      << on_empty.error().message;
  EXPECT_EQ(std::filesystem::file_size(empty), 0u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace terramesh::db
