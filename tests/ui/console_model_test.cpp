// The console's model on the in-process fake rover (tests/ground_app/fake_rover_link.hpp): what
// the operator does through it reaches the rover, refusals are kept with their reasons, the
// E-stop overtakes a slow call, telemetry pauses without loss, alarms latch.
#include "ground_app/console/console_model.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "db/archive.hpp"
#include "tests/ground_app/fake_rover_link.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::ground {
namespace {

using std::chrono::milliseconds;

// Polls the model until pred(snapshot) holds or timeout_s passes; the last snapshot.
ConsoleSnapshot WaitFor(const ConsoleModel& model,
                        const std::function<bool(const ConsoleSnapshot&)>& pred,
                        double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  ConsoleSnapshot s = model.Snapshot();
  while (!pred(s) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(milliseconds(10));
    s = model.Snapshot();
  }
  return s;
}

// Wraps a link: PlanPath blocks until released (a slow server), EmergencyStop is counted.
class GatedLink final : public RoverLink {
 public:
  explicit GatedLink(std::unique_ptr<RoverLink> inner) : inner_(std::move(inner)) {}
  void Release() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      released_ = true;
    }
    cv_.notify_all();
  }
  static std::atomic<int> estops, clears, plans_entered;
  std::function<void(TriangleMesh&)> on_mesh;  // edits each mesh served (set before use)
  static PlanRequest last_plan;                // as the console sent it

  const std::string& address() const override { return inner_->address(); }
  Status WaitForConnection(double t) override { return inner_->WaitForConnection(t); }
  Result<AcquireReport> AcquireScan(const LeaseToken& l, uint64_t s,
                                    const std::function<bool(const ProgressEvent&)>& p,
                                    const std::string& id) override {
    return inner_->AcquireScan(l, s, p, id);
  }
  Result<FetchedScan> GetScan(int64_t id, int32_t n) override { return inner_->GetScan(id, n); }
  Result<std::vector<ScanStats>> ListScans() override { return inner_->ListScans(); }
  Result<MeshBuildReport> BuildMesh(const std::string& id, const LeaseToken& l, int64_t s,
                                    const std::function<void(const ProgressEvent&)>& p) override {
    return inner_->BuildMesh(id, l, s, p);
  }
  Result<FetchedMesh> GetMesh(int64_t s) override {
    auto mesh = inner_->GetMesh(s);
    if (mesh.ok() && on_mesh) on_mesh(mesh.value().mesh);
    return mesh;
  }
  Result<MapReport> GetMap() override { return inner_->GetMap(); }
  Result<LocalizeReport> Localize(const std::string& id, const LeaseToken& l, int64_t s) override {
    return inner_->Localize(id, l, s);
  }
  Result<std::vector<CostFunctionInfo>> ListCostFunctions() override {
    return inner_->ListCostFunctions();
  }
  Result<PlanReport> PlanPath(const PlanRequest& r) override {
    ++plans_entered;
    std::unique_lock<std::mutex> lock(mutex_);
    last_plan = r;
    cv_.wait(lock, [&] { return released_; });
    lock.unlock();
    return inner_->PlanPath(r);
  }
  Result<PlanReport> GetPlan(int64_t p) override { return inner_->GetPlan(p); }
  Result<ApprovalReport> ApproveSegment(const std::string& id, const LeaseToken& l, int64_t p,
                                        int32_t i, uint64_t h, double v) override {
    return inner_->ApproveSegment(id, l, p, i, h, v);
  }
  Result<ApprovalReport> RejectSegment(const std::string& id, const LeaseToken& l, int64_t p,
                                       int32_t i, const std::string& r) override {
    return inner_->RejectSegment(id, l, p, i, r);
  }
  Result<ExecutionReport> ExecuteSegment(
      const std::string& id, const LeaseToken& l, int64_t p, int32_t i, uint64_t h,
      const std::function<bool(const ExecutionProgressReport&)>& f) override {
    return inner_->ExecuteSegment(id, l, p, i, h, f);
  }
  Result<RoverStatusReport> GetStatus() override { return inner_->GetStatus(); }
  Result<LeaseToken> AcquireLease(const std::string& id) override {
    return inner_->AcquireLease(id);
  }
  Result<LeaseToken> RenewLease(const LeaseToken& l) override { return inner_->RenewLease(l); }
  Status ReturnLease(const std::string& id, const LeaseToken& l) override {
    return inner_->ReturnLease(id, l);
  }
  Status EmergencyStop(const std::string& id, const std::string& reason) override {
    ++estops;
    return inner_->EmergencyStop(id, reason);
  }
  Status ClearEmergencyStop(const std::string& id, const LeaseToken& lease) override {
    ++clears;
    return inner_->ClearEmergencyStop(id, lease);
  }
  Result<std::unique_ptr<TelemetryStream>> StreamTelemetry(double hz) override {
    return inner_->StreamTelemetry(hz);
  }
  Result<AuditPageReport> ListAudit(int64_t after, int32_t max) override {
    return inner_->ListAudit(after, max);
  }

 private:
  std::unique_ptr<RoverLink> inner_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool released_ = false;
};
std::atomic<int> GatedLink::estops{0};
std::atomic<int> GatedLink::clears{0};
std::atomic<int> GatedLink::plans_entered{0};
PlanRequest GatedLink::last_plan;

struct Rig {
  test::FakeRover rover;
  ConsoleModel model{ConsoleConfig{}, [this](const std::string& a) { return rover.Connect(a); }};
};

bool Connected(const ConsoleSnapshot& s) {
  return s.link_state == LinkState::kConnected && s.map.mesh && !s.cost_functions.empty() &&
         !s.cost_function.empty();
}

TEST(ConsoleModelTest, ConnectsFetchesTheMapOnceAndListsCostFunctions) {
  Rig rig;
  rig.model.Connect("fake:1");
  ConsoleSnapshot s = WaitFor(rig.model, Connected);
  ASSERT_TRUE(Connected(s)) << s.link_error;
  EXPECT_GE(s.rtt_ms, 0.0);
  EXPECT_EQ(s.map.mesh->face_count(), 288u);  // the fake's 13 x 13 grid
  EXPECT_EQ(s.map.preview_mesh, s.map.mesh);  // within the preview's budget: its own preview
  EXPECT_EQ(s.map.preview_error_m, 0.0);
  EXPECT_EQ(s.map.preview_generation, s.map.generation);
  EXPECT_EQ(s.map.version, 1);
  EXPECT_EQ(s.cost_function, "distance_slope");
  ASSERT_EQ(s.parameters.size(), 2u);
  EXPECT_EQ(s.parameters[0].first, "slope_weight");
  EXPECT_EQ(s.parameters[0].second, 3.0);
  // Many status polls later, the unchanged map was fetched once.
  const int64_t polls = rig.rover.calls("GetStatus");
  s = WaitFor(rig.model,
              [&](const ConsoleSnapshot&) { return rig.rover.calls("GetStatus") >= polls + 6; });
  EXPECT_EQ(s.map.fetches, 1);
  EXPECT_EQ(rig.rover.calls("GetMesh"), 1);
  EXPECT_EQ(s.map.generation, 1);
}

// Distance from p to triangle abc (closest point by Voronoi regions; Ericson, Real-Time Collision
// Detection §5.1.5).
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Brute force over every face.
double DistanceToMesh(const Eigen::Vector3d& p, const TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (const Face& f : mesh.faces) {
    best = std::min(best, PointTriangleDistance(p, mesh.vertices[static_cast<size_t>(f[0])],
                                                mesh.vertices[static_cast<size_t>(f[1])],
                                                mesh.vertices[static_cast<size_t>(f[2])]));
  }
  return best;
}

// The fake's 120 m map, its faces' sources by quadrant of their centroid (0..3).
int32_t Quadrant(const Eigen::Vector3d& p) {
  return (p.x() < 60.0 ? 0 : 1) + (p.y() < 60.0 ? 0 : 2);
}

TEST(ConsoleModelTest, PreviewMeshIsCoarseWithinItsBoundAndKeepsSources) {
  ASSERT_NEAR(PointTriangleDistance({0.2, 0.2, 3}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 3.0, 1e-12);
  ASSERT_NEAR(PointTriangleDistance({2, -1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}), std::sqrt(2.0),
              1e-12);
  ASSERT_NEAR(PointTriangleDistance({1, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}), std::sqrt(0.5),
              1e-12);
  test::FakeRover rover;
  ConsoleConfig config;
  config.preview_max_faces = 100;  // of the fake's 288
  config.preview_max_error_m = 0.25;
  ConsoleModel model(config, [&rover](const std::string& a) -> Result<std::unique_ptr<RoverLink>> {
    auto inner = rover.Connect(a);
    if (!inner.ok()) return inner.error();
    auto link = std::make_unique<GatedLink>(std::move(inner.value()));
    link->on_mesh = [](TriangleMesh& mesh) {
      mesh.face_source.clear();
      for (size_t f = 0; f < mesh.face_count(); ++f) {
        mesh.face_source.push_back(Quadrant(mesh.FaceCentroid(f)));
      }
    };
    link->Release();
    return std::unique_ptr<RoverLink>(std::move(link));
  });
  model.Connect("fake:1");
  // The preview is made on the model's preview thread, after the mesh is shown.
  const ConsoleSnapshot s = WaitFor(model, [](const ConsoleSnapshot& x) {
    return Connected(x) && x.map.preview_generation == x.map.generation;
  });
  ASSERT_TRUE(Connected(s)) << s.link_error;
  ASSERT_EQ(s.map.preview_generation, s.map.generation);
  ASSERT_TRUE(s.map.preview_mesh);
  const TriangleMesh& full = *s.map.mesh;
  const TriangleMesh& preview = *s.map.preview_mesh;
  ASSERT_NE(&preview, &full);
  ASSERT_TRUE(preview.Validate().ok());
  EXPECT_GT(preview.face_count(), 0u);
  EXPECT_LE(static_cast<int64_t>(preview.face_count()), config.preview_max_faces);
  // The bound used: the configured one, doubled at most preview_max_doublings times.
  EXPECT_GE(s.map.preview_error_m, config.preview_max_error_m);
  EXPECT_LE(s.map.preview_error_m, config.preview_max_error_m * 16.0);
  // Its vertices are the full mesh's (no repositioning).
  for (const auto& v : preview.vertices) {
    EXPECT_TRUE(std::find(full.vertices.begin(), full.vertices.end(), v) != full.vertices.end());
  }
  // Every full-mesh vertex within the bound of the preview (the decimation's guarantee), and the
  // preview's face centroids and edge midpoints near the full surface (the estimated direction:
  // docs/terrain.md measured up to 1.35x the bound).
  double full_to_preview_m = 0.0, preview_to_full_m = 0.0;
  for (const auto& v : full.vertices) {
    full_to_preview_m = std::max(full_to_preview_m, DistanceToMesh(v, preview));
  }
  for (const Face& f : preview.faces) {
    const Eigen::Vector3d a = preview.vertices[static_cast<size_t>(f[0])];
    const Eigen::Vector3d b = preview.vertices[static_cast<size_t>(f[1])];
    const Eigen::Vector3d c = preview.vertices[static_cast<size_t>(f[2])];
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d((a + b + c) / 3.0), Eigen::Vector3d(0.5 * (a + b)),
          Eigen::Vector3d(0.5 * (b + c)), Eigen::Vector3d(0.5 * (c + a))}) {
      preview_to_full_m = std::max(preview_to_full_m, DistanceToMesh(p, full));
    }
  }
  EXPECT_LE(full_to_preview_m, s.map.preview_error_m + 1e-9);
  EXPECT_LE(preview_to_full_m, 2.0 * s.map.preview_error_m);
  // Sources kept: one per face, all four quadrants still there, and faces (which slide when a
  // vertex is removed) mostly still over their own quadrant.
  ASSERT_EQ(preview.face_source.size(), preview.face_count());
  std::set<int32_t> sources(preview.face_source.begin(), preview.face_source.end());
  EXPECT_EQ(sources, (std::set<int32_t>{0, 1, 2, 3}));
  size_t own = 0;
  for (size_t f = 0; f < preview.face_count(); ++f) {
    own += Quadrant(preview.FaceCentroid(f)) == preview.face_source[f] ? 1 : 0;
  }
  EXPECT_GE(static_cast<double>(own), 0.75 * static_cast<double>(preview.face_count()));
  // Picking stays on the full mesh: a vertical ray at (57, 33) hits the full mesh's face
  // (50, 30)-(60, 30)-(60, 40), linear between the fake's z = 0.02 x + 2 sin(0.1 y) at its corners.
  Ray ray;
  ray.origin = {57.0, 33.0, 100.0};
  ray.direction = {0, 0, -1};
  auto hit = model.Pick(ray);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->point_m.z(),
              0.02 * 57 + 2.0 * std::sin(3.0) + 0.3 * 2.0 * (std::sin(4.0) - std::sin(3.0)), 1e-9);
  std::printf(
      "preview: %zu of %zu faces, bound %.3f m, full->preview max %.4f m, "
      "preview->full max %.4f m, %zu/%zu faces over their source quadrant, %.2f ms\n",
      preview.face_count(), full.face_count(), s.map.preview_error_m, full_to_preview_m,
      preview_to_full_m, own, preview.face_count(), s.map.preview_make_ms);
}

TEST(ConsoleModelTest, PickOnTheMapIsTheMeshHeight) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  Ray ray;
  ray.origin = {35.0, 45.0, 100.0};  // inside the grid cell [30, 40] x [40, 50]
  ray.direction = {0, 0, -1};
  auto hit = rig.model.Pick(ray);
  ASSERT_TRUE(hit.has_value());
  // The fake's grid is z = 0.02 x + 2 sin(0.1 y) at its vertices, linear in between: the
  // diagonal (30, 40)-(40, 50) splits the cell; (35, 45) lies on it, halfway.
  const double z30_40 = 0.02 * 30 + 2 * std::sin(4.0), z40_50 = 0.02 * 40 + 2 * std::sin(5.0);
  EXPECT_NEAR(hit->point_m.z(), 0.5 * (z30_40 + z40_50), 1e-9);
  ray.origin = {36.0, 44.0, 100.0};
  rig.model.Pick(ray);
  const ConsoleSnapshot s = rig.model.Snapshot();
  ASSERT_TRUE(s.pick && s.previous_pick);
  EXPECT_NEAR((s.pick->point_m - s.previous_pick->point_m).head<2>().norm(), std::sqrt(2.0), 1e-9);
}

TEST(ConsoleModelTest, EarlierPlansAreKeptForComparisonNewestFirst) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  rig.model.TakeLease();  // planning needs the lease
  ASSERT_TRUE(WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.lease_held; }).lease_held);
  rig.model.SetGoal({70.0, 60.0});
  std::vector<int64_t> ids;
  for (double w : {1.0, 5.0, 9.0, 13.0, 17.0}) {
    rig.model.SetParameter("slope_weight", w);
    rig.model.RequestPlan();
    const size_t before = ids.size();
    ConsoleSnapshot s = WaitFor(rig.model, [&](const ConsoleSnapshot& x) {
      return x.plan.has_value() && (before == 0 || x.plan->plan_id != ids.back());
    });
    ASSERT_TRUE(s.plan.has_value());
    ids.push_back(s.plan->plan_id);
  }
  const ConsoleSnapshot s = rig.model.Snapshot();
  ASSERT_EQ(s.previous_plans.size(), ConsoleSnapshot::kComparedPlans);
  for (size_t k = 0; k < s.previous_plans.size(); ++k) {
    EXPECT_EQ(s.previous_plans[k].plan_id, ids[ids.size() - 2 - k]);  // newest first
    EXPECT_FALSE(s.previous_plans[k].segments.empty());
  }
}

TEST(ConsoleModelTest, ClearingTheEStopNeedsTheLease) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  rig.model.ClearEmergencyStop();
  ConsoleSnapshot s =
      WaitFor(rig.model, [](const ConsoleSnapshot& x) { return !x.refusals.empty(); });
  ASSERT_EQ(s.refusals.size(), 1u);
  EXPECT_EQ(s.refusals[0].action, "clear E-stop");
  EXPECT_NE(s.refusals[0].reason.find("lease"), std::string::npos) << s.refusals[0].reason;
  rig.model.TakeLease();
  ASSERT_TRUE(WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.lease_held; }).lease_held);
  rig.model.ClearEmergencyStop();
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) {
    return x.estop_result.find("cleared") != std::string::npos;
  });
  EXPECT_NE(s.estop_result.find("E-stop cleared by"), std::string::npos) << s.estop_result;
  EXPECT_EQ(s.refusals.size(), 1u);
}

TEST(ConsoleModelTest, LeasePlanApproveExecuteAndRefusals) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));

  // No goal: refused at once, with the reason.
  rig.model.RequestPlan();
  ConsoleSnapshot s = rig.model.Snapshot();
  ASSERT_EQ(s.refusals.size(), 1u);
  EXPECT_NE(s.refusals[0].reason.find("no goal"), std::string::npos);

  rig.model.SetGoal({70.0, 60.0});
  rig.model.SetParameter("slope_weight", 5.0);
  // Planning without the lease: the rover's refusal is kept.
  rig.model.RequestPlan();
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.refusals.size() >= 2; });
  ASSERT_EQ(s.refusals.size(), 2u);
  EXPECT_EQ(s.refusals[1].action, "plan");
  EXPECT_NE(s.refusals[1].reason.find("lease"), std::string::npos) << s.refusals[1].reason;

  rig.model.TakeLease();
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.lease_held; });
  ASSERT_TRUE(s.lease_held);
  rig.model.RequestPlan();
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.plan.has_value(); });
  ASSERT_TRUE(s.plan.has_value());
  ASSERT_GE(s.plan->segments.size(), 2u);
  EXPECT_NEAR(s.plan->goal_m.x(), 70.0, 1e-9);
  for (const auto& row : s.plan->segments) {
    EXPECT_EQ(row.state, "proposed");
    EXPECT_NEAR(row.est_time_s, row.length_m / 0.25, 1e-9);
  }

  rig.model.Approve(0);
  s = WaitFor(rig.model,
              [](const ConsoleSnapshot& x) { return x.plan->segments[0].state == "approved"; });
  EXPECT_EQ(s.plan->segments[0].state, "approved");
  EXPECT_EQ(s.plan->segments[0].decided_by, "fake-operator");  // the link's identity

  // Executing the unapproved second segment is refused; the first is driven to its end.
  rig.model.Execute(1);
  rig.model.Execute(0);
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) {
    return x.plan->segments[0].state == "done" && x.refusals.size() >= 3;
  });
  EXPECT_EQ(s.plan->segments[0].state, "done");
  EXPECT_EQ(s.plan->segments[0].outcome, "reached");
  EXPECT_EQ(s.plan->segments[1].state, "proposed");
  ASSERT_EQ(s.refusals.size(), 3u);
  EXPECT_EQ(s.refusals[2].action, "execute segment 1");
  EXPECT_NE(s.refusals[2].reason.find("unapproved"), std::string::npos) << s.refusals[2].reason;
  EXPECT_EQ(rig.rover.executions_driven(), 1);
  // The rover stands at the first segment's end.
  const Eigen::Vector3d pose = rig.rover.pose();
  EXPECT_NEAR(pose.x(), s.plan->segments[0].waypoints_map.back().x(), 1e-6);

  // Rejection under the operator's name.
  rig.model.Reject(1, "too close to the crater");
  s = WaitFor(rig.model,
              [](const ConsoleSnapshot& x) { return x.plan->segments[1].state == "rejected"; });
  EXPECT_EQ(s.plan->segments[1].rejection_reason, "too close to the crater");

  // Telemetry from the drive arrived and makes the driven path.
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.driven_path_m.size() >= 2; });
  EXPECT_GE(s.telemetry_received, 2);
  EXPECT_NEAR(s.driven_path_m.back().x(), pose.x(), 1e-6);

  rig.model.ReturnLease();
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return !x.lease_held; });
  EXPECT_FALSE(s.lease_held);
}

TEST(ConsoleModelTest, LeaseIsKeptAliveByRenewals) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  rig.model.TakeLease();
  // The fake's lease times out after 10 s: renewed at a third of that.
  ConsoleSnapshot s = WaitFor(
      rig.model, [](const ConsoleSnapshot& x) { return x.lease_renewals >= 1; }, 8.0);
  EXPECT_GE(s.lease_renewals, 1);
  EXPECT_TRUE(s.lease_held);
}

TEST(ConsoleModelTest, EStopOvertakesASlowCall) {
  test::FakeRover rover;
  GatedLink* gate = nullptr;
  ConsoleModel model(ConsoleConfig{},
                     [&](const std::string& a) -> Result<std::unique_ptr<RoverLink>> {
                       auto inner = rover.Connect(a);
                       if (!inner.ok()) return inner.error();
                       auto link = std::make_unique<GatedLink>(std::move(inner.value()));
                       gate = link.get();
                       return std::unique_ptr<RoverLink>(std::move(link));
                     });
  GatedLink::estops = 0;
  GatedLink::plans_entered = 0;
  model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(model, Connected)));
  model.TakeLease();  // planning needs the lease
  ASSERT_TRUE(WaitFor(model, [](const ConsoleSnapshot& x) { return x.lease_held; }).lease_held);
  model.SetGoal({50.0, 40.0});
  model.SetParameter("slope_weight", 5.0);
  model.RequestPlan();
  ASSERT_TRUE(WaitFor(model, [](const ConsoleSnapshot& x) { return x.busy == "planning"; }).busy ==
              "planning");
  EXPECT_EQ(GatedLink::plans_entered.load(), 1);
  // The request carries the goal, the chosen function and the operator's parameter values.
  EXPECT_EQ(GatedLink::last_plan.goal_x_m, 50.0);
  EXPECT_EQ(GatedLink::last_plan.goal_y_m, 40.0);
  EXPECT_EQ(GatedLink::last_plan.cost_function, "distance_slope");
  ASSERT_EQ(GatedLink::last_plan.parameters.size(), 2u);
  EXPECT_EQ(GatedLink::last_plan.parameters[0], std::make_pair(std::string("slope_weight"), 5.0));
  EXPECT_EQ(GatedLink::last_plan.parameters[1].first, "max_slope_deg");
  model.EmergencyStop("test: rock ahead");
  ConsoleSnapshot s =
      WaitFor(model, [](const ConsoleSnapshot& x) { return x.estops_confirmed >= 1; });
  EXPECT_EQ(s.estops_confirmed, 1);
  EXPECT_EQ(GatedLink::estops.load(), 1);
  EXPECT_EQ(s.busy, "planning");  // the plan is still blocked
  EXPECT_FALSE(s.plan.has_value());
  // The alarm stays until acknowledged.
  EXPECT_GE(s.unacknowledged_alarms, 1);
  gate->Release();
  s = WaitFor(model, [](const ConsoleSnapshot& x) { return x.plan.has_value(); });
  EXPECT_TRUE(s.plan.has_value());
  EXPECT_GE(s.unacknowledged_alarms, 1);
  model.AcknowledgeAlarms();
  s = model.Snapshot();
  EXPECT_EQ(s.unacknowledged_alarms, 0);
  int alarms = 0;
  for (const auto& e : s.events) alarms += e.severity == Severity::kAlarm ? 1 : 0;
  EXPECT_GE(alarms, 2);  // pressed and confirmed, still in the log
}

TEST(ConsoleModelTest, PausedTelemetryKeepsArriving) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  rig.model.TakeLease();
  rig.model.SetGoal({100.0, 10.0});
  rig.model.RequestPlan();
  ConsoleSnapshot s = WaitFor(
      rig.model, [](const ConsoleSnapshot& x) { return x.lease_held && x.plan.has_value(); });
  ASSERT_TRUE(s.plan.has_value());
  rig.model.SetTelemetryPaused(true);
  const size_t shown = rig.model.Snapshot().telemetry.size();
  rig.model.Approve(0);
  rig.model.Execute(0);
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) {
    return x.plan->segments[0].state == "done" && x.telemetry_stored > 0;
  });
  ASSERT_EQ(s.plan->segments[0].state, "done");
  s = WaitFor(rig.model, [&](const ConsoleSnapshot& x) {
    return static_cast<int>(x.telemetry_received) >= rig.rover.telemetry_pushed();
  });
  EXPECT_EQ(s.telemetry.size(), shown);  // frozen while paused
  EXPECT_EQ(static_cast<int>(s.telemetry_stored), rig.rover.telemetry_pushed());
  rig.model.SetTelemetryPaused(false);
  s = rig.model.Snapshot();
  EXPECT_EQ(s.telemetry.size(), s.telemetry_stored);  // all inside the 60 s window
}

TEST(ConsoleModelTest, DroppedLinkIsShownAndRecovered) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  const int n = rig.rover.calls("GetStatus");
  rig.rover.InjectFault("GetStatus", n + 2, test::Fault::kReplyLostBefore);
  ConsoleSnapshot s = WaitFor(rig.model, [](const ConsoleSnapshot& x) {
    for (const auto& e : x.events) {
      if (e.text.rfind("link back", 0) == 0) return true;
    }
    return false;
  });
  bool lost = false, back = false;
  for (const auto& e : s.events) {
    lost = lost || (e.severity == Severity::kAlarm && e.text.rfind("link lost", 0) == 0);
    back = back || e.text.rfind("link back", 0) == 0;
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(back);
  EXPECT_EQ(s.link_state, LinkState::kConnected);
}

TEST(ConsoleModelTest, RefusedConnectionIsRetried) {
  Rig rig;
  rig.rover.RefuseConnections(2);
  rig.model.Connect("fake:1");
  ConsoleSnapshot s = WaitFor(rig.model, Connected, 15.0);
  EXPECT_TRUE(Connected(s));
  bool warned = false;
  for (const auto& e : s.events) warned = warned || e.text.rfind("cannot connect", 0) == 0;
  EXPECT_TRUE(warned);
}

TEST(ConsoleModelTest, ArchiveBrowsing) {
  Rig rig;
  rig.model.Connect("fake:1");
  ASSERT_TRUE(Connected(WaitFor(rig.model, Connected)));
  const std::filesystem::path dir = test::TempDir("ui_archive");
  std::filesystem::create_directories(dir);
  const std::string missing = (dir / "missing.db").string();
  std::filesystem::remove(missing);
  rig.model.OpenArchive(missing);
  ConsoleSnapshot s =
      WaitFor(rig.model, [](const ConsoleSnapshot& x) { return !x.archive.loading; });
  EXPECT_FALSE(s.archive.listing.has_value());
  EXPECT_NE(s.archive.error.find("missing.db"), std::string::npos) << s.archive.error;

  const std::string path = (dir / "a.db").string();
  std::filesystem::remove(path);
  int64_t mission_id = -1, mesh_id = -1;
  {
    auto archive = db::Archive::Open(path);
    ASSERT_TRUE(archive.ok()) << archive.error().ToString();
    db::MissionRecord mission;
    mission.name = "ui-test";
    mission.uid = "uid-1";
    mission.started_at = Now();
    auto id = archive.value().AddMission(mission);
    ASSERT_TRUE(id.ok()) << id.error().ToString();
    mission_id = id.value();
    db::MeshRecord mesh;
    mesh.mission_id = mission_id;
    mesh.frame = "scanner";
    mesh.T_map_mesh = Pose3::Identity();
    mesh.T_map_mesh.translation() = Eigen::Vector3d(100.0, 0.0, 0.0);
    mesh.mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh.mesh.faces = {{0, 1, 2}};
    auto m = archive.value().AddMesh(mesh);
    ASSERT_TRUE(m.ok()) << m.error().ToString();
    mesh_id = m.value();
  }
  rig.model.OpenArchive(path);
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return !x.archive.loading; });
  ASSERT_TRUE(s.archive.listing.has_value()) << s.archive.error;
  ASSERT_EQ(s.archive.listing->missions.size(), 1u);
  EXPECT_EQ(s.archive.listing->missions[0].mission.name, "ui-test");
  EXPECT_EQ(s.archive.listing->missions[0].meshes, 1);
  rig.model.SelectArchiveMission(mission_id);
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return !x.archive.loading; });
  ASSERT_EQ(s.archive.meshes.size(), 1u);
  rig.model.LoadArchiveMesh(mesh_id);
  s = WaitFor(rig.model, [](const ConsoleSnapshot& x) { return x.map.origin != "rover"; });
  EXPECT_EQ(s.map.origin, "archive mesh " + std::to_string(mesh_id));
  EXPECT_EQ(s.map.mesh->face_count(), 1u);
  // In the map frame: moved by T_map_mesh.
  EXPECT_NEAR(s.map.min_m.x(), 100.0, 1e-12);
  EXPECT_NEAR(s.map.max_m.x(), 101.0, 1e-12);
  // It stays in the view while the rover's map version is unchanged (no refetch).
  const int polls = rig.rover.calls("GetStatus");
  s = WaitFor(rig.model,
              [&](const ConsoleSnapshot&) { return rig.rover.calls("GetStatus") >= polls + 6; });
  EXPECT_EQ(s.map.origin, "archive mesh " + std::to_string(mesh_id));
  EXPECT_EQ(s.map.fetches, 1);
}

}  // namespace
}  // namespace terramesh::ground
