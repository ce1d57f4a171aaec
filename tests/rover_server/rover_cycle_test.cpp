// The rover core on the simulated world without gRPC: one stop-scan-plan-go cycle (scan, mesh,
// localise, plan, approve, execute) ends at the segment's end on the simulator's truth, and the
// control loop's safety stops (E-stop within one control period and latched, a silent sensor,
// a lost link, cancellation) each stop the rover.
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "rover_server/config.hpp"
#include "rover_server/sim_rover.hpp"

namespace terramesh::rover {
namespace {

using namespace std::chrono_literals;

RoverServerConfig FastConfig() {
  RoverServerConfig c;
  c.time_scale = 50.0;
  c.link_timeout_s = 30.0;
  c.lease_timeout_s = 600.0;  // the test holds the lease without renewing it
  return c;
}

struct Cycle {
  explicit Cycle(RoverServerConfig config = FastConfig()) {
    auto built = BuildSimulatedRover(config);
    EXPECT_TRUE(built.ok()) << built.error().ToString();
    sim = std::move(built).value();
    auto g = rover().AcquireLease(ops, "test.lease", false);
    EXPECT_TRUE(g.ok());
    lease = g->lease;
    // Wait for the sensors to start.
    for (int i = 0; i < 200 && !rover().GetStatus().drivers.empty(); ++i) {
      bool ok = true;
      for (const auto& d : rover().GetStatus().drivers) ok = ok && d.ok();
      if (ok) break;
      std::this_thread::sleep_for(10ms);
    }
  }
  Rover& rover() { return *sim->rover; }

  // Scan, mesh and localise where the rover stands; returns the scan id.
  int64_t ScanMeshLocalize() {
    auto scan = rover().AcquireScan(lease, 0, {});
    EXPECT_TRUE(scan.ok()) << scan.error().ToString();
    auto mesh = rover().BuildMesh(lease, scan->stats.scan_id, {}, {});
    EXPECT_TRUE(mesh.ok()) << mesh.error().ToString();
    auto fix = rover().Localize(lease, scan->stats.scan_id, {}, {});
    EXPECT_TRUE(fix.ok()) << fix.error().ToString();
    return scan->stats.scan_id;
  }

  // A plan to (x, y), nudged north or south when that spot is impassable (a rock).
  Result<KeptPlan> Plan(double x, double y) {
    Result<KeptPlan> plan = NotFound("no attempt");
    for (double dy : {0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0}) {
      PlanOptions o;
      o.goal_x_m = x;
      o.goal_y_m = y + dy;
      o.cost_function = "distance_slope";
      plan = rover().PlanPath(lease, ops, o, {});
      if (plan.ok()) return plan;
    }
    return plan;
  }

  std::shared_ptr<Execution> ApproveAndExecute(const KeptPlan& plan, int32_t index) {
    const auto& seg = plan.segments[static_cast<size_t>(index)];
    EXPECT_TRUE(rover().ApproveSegment(lease, ops, plan.plan_id, index, seg.hash, 600).ok());
    auto e = rover().ExecuteSegment(lease, plan.plan_id, index, seg.hash);
    EXPECT_TRUE(e.ok()) << e.error().ToString();
    return e.ok() ? *e : nullptr;
  }

  std::unique_ptr<SimulatedRover> sim;
  api::Principal ops{"ops", api::Role::kOperator, api::AuthMethod::kCertificate};
  Lease lease;
};

TEST(RoverCycleTest, MeshingReportsItsStagesLiveAndACancelledMeshIsNotKept) {
  Cycle c;
  auto scan = c.rover().AcquireScan(c.lease, 0, {});
  ASSERT_TRUE(scan.ok()) << scan.error().ToString();
  const int64_t id = scan->stats.scan_id;
  // Cancelled after the triangulation (the call went away): an error, nothing kept.
  bool alive = true;
  auto cancelled = c.rover().BuildMesh(
      c.lease, id, {}, [&] { return alive; },
      [&](std::string_view stage, double, double) {
        if (stage == "delaunay") alive = false;
        return true;
      });
  ASSERT_FALSE(cancelled.ok());
  EXPECT_FALSE(c.rover().GetMesh(id).ok());
  // Then meshed whole, each stage seen once, in order.
  std::vector<std::string> stages;
  auto mesh = c.rover().BuildMesh(c.lease, id, {}, {}, [&](std::string_view stage, double, double) {
    stages.emplace_back(stage);
    return true;
  });
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(stages, (std::vector<std::string>{"delaunay", "shadow_filter", "decimation"}));
  EXPECT_TRUE(c.rover().GetMesh(id).ok());
}

TEST(RoverCycleTest, ScanMeshLocalizePlanApproveExecuteReachesTheSegmentEnd) {
  Cycle c;
  const int64_t scan = c.ScanMeshLocalize();
  auto map = c.rover().Map();
  ASSERT_TRUE(map.ok());
  ASSERT_EQ(map->scans.size(), 1u);
  EXPECT_EQ(map->scans[0].scan_id, scan);
  EXPECT_TRUE(map->scans[0].in_composite) << map->scans[0].composite_note;
  const Eigen::Vector3d start = c.rover().Pose().T_map_base.translation();
  auto plan = c.Plan(start.x() + 18.0, start.y() + 6.0);
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  ASSERT_GE(plan->segments.size(), 1u);
  EXPECT_EQ(c.rover().GetStatus().state, RoverState::kAwaitingApproval);
  auto e = c.ApproveAndExecute(*plan, 0);
  ASSERT_TRUE(e);
  EXPECT_EQ(c.rover().GetStatus().state, RoverState::kDriving);
  auto done = e->WaitDone(120s);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, ExecutionOutcome::kReached) << done->message;
  // On odometry alone (no fix during the segment): 3D odometry drifts ~1-2 % of the distance.
  EXPECT_LT(done->end_error_true_m, 0.05 + 0.02 * done->distance_m) << done->message;
  EXPECT_GT(done->distance_m, 10.0);
  EXPECT_NE(c.rover().GetStatus().state, RoverState::kDriving);
  auto kept = c.rover().GetPlan(plan->plan_id);
  EXPECT_EQ(kept->segments[0].status, SegmentStatus::kDone);
  std::cout << "segment: " << done->distance_m << " m in " << done->duration_s << " s rover, "
            << done->wall_s << " s wall; end error " << done->end_error_true_m << " m true, "
            << done->end_error_estimated_m << " m estimated\n";
}

// The kidnapped rover's tool: with no pose prior, a second scan from the same spot is found on
// the map the first one built (spin images, RANSAC, verification, ICP).
TEST(RoverCycleTest, GlobalLocalizeFindsTheRoverOnItsMap) {
  Cycle c;
  c.ScanMeshLocalize();
  auto scan = c.rover().AcquireScan(c.lease, 0, {});
  ASSERT_TRUE(scan.ok());
  auto found = c.rover().GlobalLocalize(c.lease, scan->stats.scan_id, /*dry_run=*/true, 1, {});
  ASSERT_TRUE(found.ok()) << found.error().ToString();
  EXPECT_TRUE(found->healthy) << found->health;
  EXPECT_GT(found->verified_fraction, 0.3);
  ASSERT_TRUE(found->has_true_pose);
  EXPECT_LT(found->position_error_m, 0.3);
  EXPECT_LT(std::abs(found->yaw_error_rad), DegToRad(2.0));
  EXPECT_FALSE(found->applied);  // a dry run
}

TEST(RoverCycleTest, EmergencyStopZeroesTheCommandWithinOnePeriodAndLatches) {
  Cycle c;
  c.ScanMeshLocalize();
  const Eigen::Vector3d start = c.rover().Pose().T_map_base.translation();
  auto plan = c.Plan(start.x() + 15.0, start.y());
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  auto e = c.ApproveAndExecute(*plan, 0);
  ASSERT_TRUE(e);
  while (c.rover().GetStatus().odometer_m < 1.0) std::this_thread::sleep_for(5ms);
  const EStopReport stop = c.rover().EmergencyStop("ops", "test");
  EXPECT_TRUE(stop.was_driving);
  EXPECT_GT(stop.control_period_s, 0.0);
  EXPECT_LE(stop.applied_after_s, stop.control_period_s + 1e-9);
  EXPECT_EQ(stop.v_commanded_mps, 0.0);
  auto done = e->WaitDone(30s);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, ExecutionOutcome::kEmergencyStop);
  EXPECT_EQ(c.rover().GetStatus().state, RoverState::kEStopped);
  // Latched: still stopped, refusals name the state, only the lease holder clears it.
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(c.rover().GetStatus().state, RoverState::kEStopped);
  auto scan = c.rover().AcquireScan(c.lease, 0, {});
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.error().message.find("E_STOPPED"), std::string::npos);
  EXPECT_FALSE(c.rover().ClearEmergencyStop(Lease{"x", 1}, c.ops).ok());
  // Pressed by "ops": another operator may not clear it, a supervisor may.
  const api::Principal other{"eve", api::Role::kOperator, api::AuthMethod::kCertificate};
  const Status by_other = c.rover().ClearEmergencyStop(c.lease, other);
  ASSERT_FALSE(by_other.ok());
  EXPECT_EQ(by_other.error().code, ErrorCode::kPermissionDenied);
  EXPECT_NE(by_other.error().message.find("pressed by ops"), std::string::npos)
      << by_other.error().message;
  ASSERT_TRUE(c.rover().ClearEmergencyStop(c.lease, c.ops).ok());
  EXPECT_NE(c.rover().GetStatus().state, RoverState::kEStopped);
}

TEST(RoverCycleTest, ASilentImuStopsTheRoverAndRefusesMotion) {
  RoverServerConfig config = FastConfig();
  config.fault_imu_silent_after_m = 1.5;
  Cycle c(config);
  c.ScanMeshLocalize();
  const Eigen::Vector3d start = c.rover().Pose().T_map_base.translation();
  auto plan = c.Plan(start.x() + 15.0, start.y());
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  auto e = c.ApproveAndExecute(*plan, 0);
  ASSERT_TRUE(e);
  auto done = e->WaitDone(60s);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, ExecutionOutcome::kSensorFault) << done->message;
  EXPECT_NE(done->message.find("imu"), std::string::npos) << done->message;
  EXPECT_LT(done->distance_m, 1.5 + 0.5);
  const auto status = c.rover().GetStatus();
  EXPECT_EQ(status.state, RoverState::kFault);
  EXPECT_NE(status.fault.find("imu"), std::string::npos) << status.fault;
  // No motion on stale data: a new plan and approval are refused at execution.
  auto replan = c.Plan(start.x() + 15.0, start.y());
  ASSERT_TRUE(replan.ok()) << replan.error().ToString();
  const auto& seg = replan->segments[0];
  ASSERT_TRUE(c.rover().ApproveSegment(c.lease, c.ops, replan->plan_id, 0, seg.hash, 60).ok());
  auto refused = c.rover().ExecuteSegment(c.lease, replan->plan_id, 0, seg.hash);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(refused.error().message.find("imu"), std::string::npos) << refused.error().message;
}

TEST(RoverCycleTest, EveryClientSilentStopsTheRover) {
  RoverServerConfig config = FastConfig();
  config.link_timeout_s = 0.5;
  Cycle c(config);
  c.ScanMeshLocalize();
  const Eigen::Vector3d start = c.rover().Pose().T_map_base.translation();
  auto plan = c.Plan(start.x() + 15.0, start.y());
  ASSERT_TRUE(plan.ok()) << plan.error().ToString();
  auto e = c.ApproveAndExecute(*plan, 0);
  ASSERT_TRUE(e);
  auto done = e->WaitDone(30s);  // nobody calls NoteClientActivity
  ASSERT_TRUE(done);
  EXPECT_EQ(done->outcome, ExecutionOutcome::kLinkLost) << done->message;
  EXPECT_LT(done->wall_s, 2.0);
}

}  // namespace
}  // namespace terramesh::rover
