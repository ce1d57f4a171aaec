// The rover's own logic without gRPC: the state machine's refusals, the lease (epochs, expiry,
// stale tokens), approvals pinned to the segment hash with every refusal, idempotent request
// ids, and the telemetry fan-out (rates, bounded drop-oldest queues, events).
#include <atomic>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "rover_server/lease.hpp"
#include "rover_server/plan_book.hpp"
#include "rover_server/request_log.hpp"
#include "rover_server/state_machine.hpp"
#include "rover_server/telemetry_hub.hpp"

namespace terramesh::rover {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(StateMachineTest, OneActivityAtATimeAndRefusalsNameTheState) {
  StateMachine m;
  std::vector<std::pair<RoverState, RoverState>> changes;
  m.SetListener([&](RoverState a, RoverState b, const std::string&) { changes.push_back({a, b}); });
  EXPECT_EQ(m.state(), RoverState::kIdle);
  auto scan = m.Begin(Activity::kScan, "scan 1");
  ASSERT_TRUE(scan.ok());
  EXPECT_EQ(m.state(), RoverState::kScanning);
  auto plan = m.Begin(Activity::kPlan, "goal (60, 20)");
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_TRUE(Contains(plan.error().message, "SCANNING")) << plan.error().message;
  EXPECT_TRUE(Contains(plan.error().message, "scan 1"));
  scan->Release();
  EXPECT_EQ(m.state(), RoverState::kIdle);
  m.SetPlanPending(true);
  EXPECT_EQ(m.state(), RoverState::kAwaitingApproval);
  {
    auto drive = m.Begin(Activity::kDrive, "segment 0 of plan 1");
    ASSERT_TRUE(drive.ok());
    EXPECT_EQ(m.state(), RoverState::kDriving);
  }
  EXPECT_EQ(m.state(), RoverState::kAwaitingApproval);
  const std::vector<std::pair<RoverState, RoverState>> expected = {
      {RoverState::kIdle, RoverState::kScanning},
      {RoverState::kScanning, RoverState::kIdle},
      {RoverState::kIdle, RoverState::kAwaitingApproval},
      {RoverState::kAwaitingApproval, RoverState::kDriving},
      {RoverState::kDriving, RoverState::kAwaitingApproval}};
  EXPECT_EQ(changes, expected);
}

TEST(StateMachineTest, EStopLatchesOverEverythingAndFaultRefusesMotion) {
  StateMachine m;
  m.SetEStop("by ops: rock ahead");
  EXPECT_EQ(m.state(), RoverState::kEStopped);
  for (Activity a :
       {Activity::kScan, Activity::kMesh, Activity::kLocalize, Activity::kPlan, Activity::kDrive}) {
    auto r = m.Begin(a, "x");
    ASSERT_FALSE(r.ok()) << ToString(a);
    EXPECT_TRUE(Contains(r.error().message, "E_STOPPED")) << r.error().message;
    EXPECT_TRUE(Contains(r.error().message, "rock ahead"));
  }
  m.SetEStop(std::nullopt);
  m.SetFault("imu (sim): TIMEOUT");
  EXPECT_EQ(m.state(), RoverState::kFault);
  EXPECT_FALSE(m.Begin(Activity::kDrive, "seg").ok());
  EXPECT_FALSE(m.Begin(Activity::kScan, "scan").ok());
  auto plan = m.Begin(Activity::kPlan, "plan");  // computing is safe in a fault
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(m.state(), RoverState::kFault);  // the fault is what is shown
  plan->Release();
  m.SetFault(std::nullopt);
  EXPECT_EQ(m.state(), RoverState::kIdle);
}

TEST(LeaseTest, OneHolderEpochsExpiryAndStaleTokens) {
  ManualWallClock clock;
  LeaseManager leases(LeaseConfig{2.0}, clock);
  EXPECT_FALSE(leases.Check(Lease{}).ok());
  EXPECT_TRUE(Contains(leases.Check(Lease{}).error().message, "no lease given"));
  EXPECT_EQ(leases.Acquire("").error().code, ErrorCode::kInvalidArgument);
  auto a = leases.Acquire("ops");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->lease.epoch, 1u);
  EXPECT_EQ(a->lease.id.size(), 32u);
  EXPECT_TRUE(leases.Check(a->lease).ok());
  auto b = leases.Acquire("intruder");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_TRUE(Contains(b.error().message, "held by ops")) << b.error().message;
  Lease forged = a->lease;
  forged.id[0] = forged.id[0] == 'a' ? 'b' : 'a';
  EXPECT_TRUE(Contains(leases.Check(forged).error().message, "unknown lease id"));

  clock.Advance(1.5);
  ASSERT_TRUE(leases.Renew(a->lease).ok());  // keep-alive: 2 s from now
  clock.Advance(1.5);
  EXPECT_TRUE(leases.Check(a->lease).ok());
  EXPECT_TRUE(leases.Held());
  clock.Advance(0.6);  // 2.1 s since the renewal
  EXPECT_FALSE(leases.Held());
  const Status expired = leases.Check(a->lease);
  ASSERT_FALSE(expired.ok());
  EXPECT_TRUE(Contains(expired.error().message, "expired 0.1 s ago")) << expired.error().message;
  EXPECT_FALSE(leases.Renew(a->lease).ok());

  auto c = leases.Acquire("intruder");  // the expired lease no longer blocks
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->lease.epoch, 2u);
  const Status stale = leases.Check(a->lease);
  EXPECT_TRUE(Contains(stale.error().message, "stale lease: epoch 1, the current lease is epoch 2"))
      << stale.error().message;
  ASSERT_TRUE(leases.Return(c->lease).ok());
  EXPECT_TRUE(Contains(leases.Check(c->lease).error().message, "was returned"));
  EXPECT_FALSE(leases.status().held);
  EXPECT_EQ(leases.status().epoch, 2u);
}

TEST(LeaseTest, OnlyTheHoldersRetryGetsItsTokenAgainAndBreakingEndsTheOldLease) {
  ManualWallClock clock;
  LeaseManager leases(LeaseConfig{10.0}, clock);
  auto a = leases.Acquire("ops", "ops.lease.1");
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a->retry);
  // The holder's retry of the same request: the same lease, no new epoch.
  auto again = leases.Acquire("ops", "ops.lease.1");
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->retry);
  EXPECT_EQ(again->lease.id, a->lease.id);
  EXPECT_EQ(again->lease.epoch, 1u);
  // Another caller with the holder's request id gets a refusal, never the token.
  auto thief = leases.Acquire("mallory", "ops.lease.1");
  ASSERT_FALSE(thief.ok());
  EXPECT_FALSE(Contains(thief.error().message, a->lease.id)) << thief.error().message;
  // The holder with a new request id is refused too: it already holds the lease.
  EXPECT_FALSE(leases.Acquire("ops", "ops.lease.2").ok());
  // Breaking the lease ends it and names whose it was.
  auto broken = leases.Acquire("chief", "chief.1", /*break_existing=*/true);
  ASSERT_TRUE(broken.ok());
  EXPECT_EQ(broken->broken_holder, "ops");
  EXPECT_EQ(broken->lease.epoch, 2u);
  EXPECT_TRUE(Contains(leases.Check(a->lease).error().message, "stale lease"));
  // After the lease is returned, the old request id does not bring it back.
  ASSERT_TRUE(leases.Return(broken->lease).ok());
  auto late = leases.Acquire("chief", "chief.1");
  ASSERT_TRUE(late.ok());
  EXPECT_FALSE(late->retry);
  EXPECT_EQ(late->lease.epoch, 3u);
}

KeptPlan TwoSegmentPlan() {
  KeptPlan p;
  p.map_version = 3;
  p.cost_profile = "distance_slope:slope_weight=2";
  p.start = {10.0, 20.0, 0.5};
  PlannedSegment s0;
  s0.index = 0;
  s0.waypoints = {{10, 20, 1}, {20, 25, 1.2}, {32, 30, 1.5}};
  s0.start = p.start;
  PlannedSegment s1;
  s1.index = 1;
  s1.waypoints = {{32, 30, 1.5}, {50, 40, 2}};
  s1.start = {32, 30, 0.4};
  p.segments = {s0, s1};
  return p;
}

TEST(PlanBookTest, HashPinsMapVersionWaypointsProfileAndStartPose) {
  const KeptPlan p = TwoSegmentPlan();
  const auto& w = p.segments[0].waypoints;
  const uint64_t h = SegmentHash(3, p.cost_profile, w, p.start);
  EXPECT_EQ(h, SegmentHash(3, p.cost_profile, w, p.start));
  EXPECT_NE(h, SegmentHash(4, p.cost_profile, w, p.start));
  EXPECT_NE(h, SegmentHash(3, "distance", w, p.start));
  auto moved = w;
  moved[1].x() += 1e-9;
  EXPECT_NE(h, SegmentHash(3, p.cost_profile, moved, p.start));
  guidance::Pose2 start = p.start;
  start.yaw_rad += 1e-9;
  EXPECT_NE(h, SegmentHash(3, p.cost_profile, w, start));
  // Known answer of the documented byte layout (FNV-1a 64 of an empty profile, no waypoints,
  // version 0 and a zero start pose), recomputed independently in tests/python.
  EXPECT_EQ(SegmentHash(0, "", {}, guidance::Pose2{}), 0xa09d945a1cd8d6e5ull);
}

TEST(PlanBookTest, EveryRefusalOfExecuteSaysWhich) {
  ManualWallClock clock;
  PlanBook book(clock);
  const KeptPlan plan = book.Add(TwoSegmentPlan());
  EXPECT_EQ(plan.plan_id, 1);
  const PlannedSegment& s0 = plan.segments[0];
  EXPECT_EQ(s0.hash, SegmentHash(3, plan.cost_profile, s0.waypoints, s0.start));
  ExecutionChecks ok{3, {10.0, 20.0}, 1.0};
  auto refused = [&](int32_t index, uint64_t hash, const ExecutionChecks& c) {
    auto r = book.CheckExecutable(1, index, hash, c);
    EXPECT_FALSE(r.ok());
    if (r.ok()) return std::string();
    EXPECT_EQ(r.error().code, ErrorCode::kFailedPrecondition);
    return r.error().message;
  };
  EXPECT_TRUE(Contains(refused(0, s0.hash, ok), "unapproved"));
  // Approving a hash the operator did not see is refused.
  auto bad = book.Approve(1, 0, s0.hash ^ 1, "ops", 60);
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(Contains(bad.error().message, "altered"));
  EXPECT_EQ(book.Approve(1, 0, s0.hash, "", 60).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(book.Approve(1, 0, s0.hash, "ops", 0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(book.Approve(1, 5, s0.hash, "ops", 60).error().code, ErrorCode::kNotFound);
  EXPECT_EQ(book.Approve(9, 0, s0.hash, "ops", 60).error().code, ErrorCode::kNotFound);
  auto approval = book.Approve(1, 0, s0.hash, "ops", 60);
  ASSERT_TRUE(approval.ok());
  EXPECT_EQ(ToSeconds(approval->expires_at - approval->decided_at), 60.0);
  EXPECT_TRUE(book.CheckExecutable(1, 0, s0.hash, ok).ok());
  EXPECT_TRUE(Contains(refused(0, s0.hash + 1, ok), "altered"));
  EXPECT_TRUE(Contains(refused(0, s0.hash, {4, {10.0, 20.0}, 1.0}),
                       "stale: the map changed from version 3 to 4"));
  EXPECT_TRUE(Contains(refused(0, s0.hash, {3, {12.0, 20.0}, 1.0}),
                       "stale: the rover is 2.00 m from the segment's start"));
  clock.Advance(60.5);
  EXPECT_TRUE(Contains(refused(0, s0.hash, ok), "approval expired 0.5 s ago"));
  // Re-approval renews it.
  ASSERT_TRUE(book.Approve(1, 0, s0.hash, "ops", 60).ok());
  EXPECT_TRUE(book.CheckExecutable(1, 0, s0.hash, ok).ok());
  // One execution per approval.
  ASSERT_TRUE(book.SetStatus(1, 0, SegmentStatus::kDone, "reached").ok());
  EXPECT_TRUE(Contains(refused(0, s0.hash, ok), "DONE"));
  // A rejected segment can never run.
  auto rejected = book.Reject(1, 1, "ops", "too close to the crater");
  ASSERT_TRUE(rejected.ok());
  EXPECT_TRUE(Contains(refused(1, plan.segments[1].hash, {3, {32.0, 30.0}, 1.0}),
                       "rejected by ops: too close to the crater"));
  EXPECT_FALSE(book.Approve(1, 1, plan.segments[1].hash, "ops", 60).ok());
  EXPECT_FALSE(book.CurrentPlanPending());
}

RequestKey Key(const std::string& method, const std::string& id, const std::string& scope = "ops",
               const std::string& digest = "d1") {
  return RequestKey{scope, method, id, digest};
}

TEST(RequestLogTest, ARetryReplaysTheFirstOutcomeAndWaitsForARunningOne) {
  RequestLog log(2);
  auto first = log.Begin(Key("PlanPath", "r1"));
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->replay());
  std::atomic<bool> second_done{false};
  auto second = std::async(std::launch::async, [&] {
    auto t = log.Begin(Key("PlanPath", "r1"));
    second_done = true;
    return t.ok() && t->replay() ? t->replay()->response : std::string("ran");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(second_done.load());  // waits while the first runs
  first->Finish(RecordedOutcome::Success("plan 7"));
  EXPECT_EQ(second.get(), "plan 7");
  // The same id on another method is another request; an empty id is never deduplicated.
  auto other = log.Begin(Key("Localize", "r1"));
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(other->replay());
  other->Finish(RecordedOutcome::Failure(FailedPrecondition("busy")));
  auto again = log.Begin(Key("Localize", "r1"));
  ASSERT_TRUE(again->replay());
  EXPECT_FALSE(again->replay()->ok);
  EXPECT_EQ(again->replay()->error.message, "busy");
  auto anon = log.Begin(Key("PlanPath", ""));
  EXPECT_FALSE(anon->replay());
  // A call that died without finishing lets the retry run.
  { auto dropped = log.Begin(Key("AcquireScan", "r2")); }
  auto retry = log.Begin(Key("AcquireScan", "r2"));
  EXPECT_FALSE(retry->replay());
  retry->Finish(RecordedOutcome::Success("scan 3"));
  // Capacity 2: the oldest outcome is forgotten.
  EXPECT_FALSE(log.Begin(Key("PlanPath", "r1"))->replay());
  EXPECT_EQ(log.replays(), 2);
}

TEST(RequestLogTest, AnIdBelongsToItsCallerAndToOneRequest) {
  RequestLog log;
  auto first = log.Begin(Key("PlanPath", "mission.s1.plan", "runner", "goal-A"));
  ASSERT_TRUE(first.ok());
  first->Finish(RecordedOutcome::Success("plan to A"));
  // Another principal's call with the same id is its own request: it runs, it sees nothing.
  auto planted = log.Begin(Key("PlanPath", "mission.s1.plan", "mallory", "goal-A"));
  ASSERT_TRUE(planted.ok());
  EXPECT_FALSE(planted->replay());
  planted->Finish(RecordedOutcome::Success("plan to B"));
  // The owner's retry of the same request replays its own outcome, not the other's.
  auto retry = log.Begin(Key("PlanPath", "mission.s1.plan", "runner", "goal-A"));
  ASSERT_TRUE(retry.ok());
  ASSERT_TRUE(retry->replay());
  EXPECT_EQ(retry->replay()->response, "plan to A");
  // The same id with different arguments is refused, naming the id.
  auto changed = log.Begin(Key("PlanPath", "mission.s1.plan", "runner", "goal-C"));
  ASSERT_FALSE(changed.ok());
  EXPECT_EQ(changed.error().code, ErrorCode::kAlreadyExists);
  EXPECT_NE(changed.error().message.find("'mission.s1.plan'"), std::string::npos)
      << changed.error().message;
  // A scope that includes an epoch makes an id reusable under the next epoch.
  auto epoch1 = log.Begin(Key("ClearEmergencyStop", "clear", "ops/estop 1"));
  epoch1->Finish(RecordedOutcome::Success("cleared 1"));
  auto epoch2 = log.Begin(Key("ClearEmergencyStop", "clear", "ops/estop 2"));
  ASSERT_TRUE(epoch2.ok());
  EXPECT_FALSE(epoch2->replay());
}

TEST(RequestLogTest, KeptOutcomesStayWithinTheByteBudget) {
  RequestLog log(1000000, 1 << 20);  // 1 MiB
  const std::string response(10000, 'r');
  for (int i = 0; i < 1000; ++i) {
    auto t = log.Begin(Key("PlanPath", "id" + std::to_string(i)));
    ASSERT_TRUE(t.ok());
    t->Finish(RecordedOutcome::Success(response));
    ASSERT_LE(log.bytes(), size_t{1} << 20) << "after " << i + 1 << " outcomes";
  }
  EXPECT_GE(log.size(), 90u);  // ~100 outcomes of 10 kB fit
  EXPECT_LE(log.size(), 105u);
  // The newest is kept, the oldest is gone.
  EXPECT_TRUE(log.Begin(Key("PlanPath", "id999"))->replay());
  EXPECT_FALSE(log.Begin(Key("PlanPath", "id0"))->replay());
}

TelemetrySample SampleAt(Time wall, int i) {
  TelemetrySample s;
  s.wall = wall;
  s.progress_m = i;
  return s;
}

TEST(TelemetryHubTest, EachSubscriptionGetsItsRateAndASlowOneDropsOnlyItsOldest) {
  TelemetryHub hub;
  auto fast = hub.Subscribe(50.0, 1000);
  auto slow = hub.Subscribe(10.0, 1000);
  auto stuck = hub.Subscribe(50.0, 4);  // never read until the end
  const Time t0 = FromUnixNanos(0);
  RoverEventRecord e;
  e.kind = "state";
  e.message = "IDLE -> DRIVING";
  for (int i = 0; i < 100; ++i) {  // 2 s at 50 Hz
    if (i == 30) hub.PublishEvent(e);
    hub.Publish(SampleAt(t0 + FromSeconds(0.02 * i), i));
  }
  std::vector<TelemetrySample> got_fast, got_slow;
  while (auto s = fast->Pop(std::chrono::milliseconds(0))) got_fast.push_back(*s);
  while (auto s = slow->Pop(std::chrono::milliseconds(0))) got_slow.push_back(*s);
  EXPECT_EQ(got_fast.size(), 100u);
  EXPECT_NEAR(static_cast<double>(got_slow.size()), 20.0, 1.0);
  for (size_t i = 0; i < got_fast.size(); ++i) {
    EXPECT_EQ(got_fast[i].sequence, static_cast<int64_t>(i) + 1);
    EXPECT_EQ(got_fast[i].dropped, 0);
  }
  // The event rides on the first sample each subscription pops after it.
  int fast_events = 0, slow_events = 0;
  for (const auto& s : got_fast) fast_events += static_cast<int>(s.events.size());
  for (const auto& s : got_slow) slow_events += static_cast<int>(s.events.size());
  EXPECT_EQ(fast_events, 1);
  EXPECT_EQ(slow_events, 1);
  EXPECT_EQ(got_fast[0].events.size(), 1u);  // popped after everything was published
  // The stuck client kept only its 4 newest samples; the sequence numbers show the gap.
  EXPECT_EQ(stuck->queued(), 4u);
  EXPECT_EQ(stuck->dropped(), 96);
  auto newest = stuck->Pop(std::chrono::milliseconds(0));
  ASSERT_TRUE(newest);
  EXPECT_EQ(newest->progress_m, 96.0);
  EXPECT_EQ(newest->sequence, 97);
  EXPECT_EQ(newest->dropped, 96);
  EXPECT_EQ(hub.subscribers(), 3u);
  slow.reset();
  EXPECT_EQ(hub.subscribers(), 2u);
  hub.CloseAll();
  EXPECT_FALSE(fast->Pop(std::chrono::milliseconds(1000)));  // closed: returns at once
}

}  // namespace
}  // namespace terramesh::rover
