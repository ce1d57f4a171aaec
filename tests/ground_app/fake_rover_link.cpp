#include "tests/ground_app/fake_rover_link.hpp"

#include <cmath>

namespace terramesh::test {

using namespace ground;

namespace {

uint64_t Fnv(int64_t a, int64_t b) {
  uint64_t h = 14695981039346656037ull;
  for (int64_t v : {a, b}) {
    for (int k = 0; k < 8; ++k) {
      h ^= static_cast<uint64_t>(v >> (8 * k)) & 0xFF;
      h *= 1099511628211ull;
    }
  }
  return h;
}

constexpr double kWorld_m = 120.0;

}  // namespace

class FakeTelemetryStream final : public TelemetryStream {
 public:
  FakeTelemetryStream(FakeRover& rover, std::shared_ptr<FakeRover::Stream> stream)
      : rover_(rover), stream_(std::move(stream)) {}
  std::vector<TelemetryReport> Drain() override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    std::vector<TelemetryReport> out;
    out.swap(stream_->samples);
    return out;
  }
  Status status() const override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    return stream_->closed ? Status(Unavailable("fake: telemetry stream ended")) : Status::Ok();
  }

 private:
  FakeRover& rover_;
  std::shared_ptr<FakeRover::Stream> stream_;
};

FakeRover::FakeRover(FakeRoverConfig config)
    : config_(config), x_(config.start_x_m), y_(config.start_y_m), yaw_(config.start_yaw_rad) {}

void FakeRover::InjectFault(const std::string& method, int nth, Fault fault) {
  std::lock_guard<std::mutex> lock(mutex_);
  faults_[{method, nth}] = fault;
}
void FakeRover::LinkDownFor(int attempts) {
  std::lock_guard<std::mutex> lock(mutex_);
  link_down_ = attempts;
}
void FakeRover::RefuseConnections(int n) {
  std::lock_guard<std::mutex> lock(mutex_);
  refuse_ = n;
}
int FakeRover::scans_taken() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return scans_taken_;
}
int FakeRover::executions_driven() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return executions_;
}
int FakeRover::plans_made() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return plans_made_;
}
int FakeRover::telemetry_pushed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return telemetry_pushed_;
}
int FakeRover::restarts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return restarts_;
}
int FakeRover::calls(const std::string& method) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = calls_.find(method);
  return it == calls_.end() ? 0 : it->second;
}
Eigen::Vector3d FakeRover::pose() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {x_, y_, yaw_};
}
double FakeRover::odometer_m() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return odometer_;
}

FakeRover::Gate FakeRover::Enter(const std::string& method) {
  const int n = ++calls_[method];
  auto it = faults_.find({method, n});
  if (it == faults_.end()) return Gate::kGo;
  switch (it->second) {
    case Fault::kReplyLostBefore:
      return Gate::kLostBefore;
    case Fault::kReplyLostAfter:
      return Gate::kLostAfter;
    case Fault::kRestart:
      return Gate::kRestart;
  }
  return Gate::kGo;
}

void FakeRover::RestartLocked() {
  ++restarts_;
  t_s_ = 0.0;
  next_scan_ = next_plan_ = map_version_ = 1;
  scans_.clear();
  scan_poses_.clear();
  plans_.clear();
  scan_requests_.clear();
  plan_requests_.clear();
  mesh_requests_.clear();
  localize_requests_.clear();
  approval_requests_.clear();
  execution_requests_.clear();
  lease_requests_.clear();
  lease_ = LeaseToken{};
  lease_held_ = false;
  epoch_ = 0;
  event_sequence_ = 0;
  for (auto& s : streams_) s->closed = true;
  streams_.clear();
}

Status FakeRover::CheckLease(const LeaseToken& lease) const {
  if (!lease_held_ || lease.lease_id != lease_.lease_id || lease.epoch != lease_.epoch) {
    return FailedPrecondition("fake: lease epoch " + std::to_string(lease.epoch) +
                              " is not the current lease");
  }
  return Status::Ok();
}

Pose3 FakeRover::PoseNow() const { return MakePose2D(x_, y_, yaw_, 0.0); }

void FakeRover::PushTelemetry(RoverState state) {
  TelemetryReport t;
  t.stamp = RoverTime();
  t.state = state;
  t.T_map_base_estimated = PoseNow();
  t.T_map_base_true = MakePose2D(x_ - truth_offset_m_ * std::sin(yaw_),
                                 y_ + truth_offset_m_ * std::cos(yaw_), yaw_, 0.0);
  t.v_measured_mps = state == RoverState::kDriving ? config_.speed_mps : 0.0;
  ++event_sequence_;
  t.events.push_back({t.stamp, "state", std::string(ToString(state)), event_sequence_});
  for (auto& s : streams_) {
    t.sequence = static_cast<int64_t>(s->samples.size()) + 1;
    s->samples.push_back(t);
  }
  ++telemetry_pushed_;
}

// The identity the fake rover knows its one client by.
constexpr const char* kIdentity = "fake-operator";

class FakeRoverLink final : public RoverLink {
 public:
  FakeRoverLink(FakeRover& rover, std::string address)
      : rover_(rover), address_(std::move(address)) {}

  const std::string& address() const override { return address_; }

  Status WaitForConnection(double) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    if (rover_.link_down_ > 0) {
      --rover_.link_down_;
      return Unavailable("fake: " + address_ + " does not answer");
    }
    return Status::Ok();
  }

  Result<AcquireReport> AcquireScan(const LeaseToken& lease, uint64_t noise_seed,
                                    const std::function<bool(const ProgressEvent&)>& on_progress,
                                    const std::string& request_id) override {
    AcquireReport report;
    {
      std::lock_guard<std::mutex> lock(rover_.mutex_);
      const auto gate = rover_.Enter("AcquireScan");
      if (gate == FakeRover::Gate::kLostBefore) return Lost("AcquireScan");
      if (gate == FakeRover::Gate::kRestart) return Restart("AcquireScan");
      TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
      int64_t id = 0;
      auto it = rover_.scan_requests_.find(request_id);
      if (!request_id.empty() && it != rover_.scan_requests_.end()) {
        id = it->second;
      } else {
        id = rover_.next_scan_++;
        Scan scan;
        scan.id = id;
        scan.grid = {4, 4, -0.2, -0.2, 0.1, 0.1};
        for (int32_t r = 0; r < 4; ++r) {
          for (int32_t c = 0; c < 4; ++c) {
            scan.points_scanner.emplace_back(5.0 + r, 0.5 * c - 1.0, -1.5);
            scan.row.push_back(r);
            scan.col.push_back(c);
          }
        }
        scan.T_map_scanner_estimated = rover_.PoseNow();
        scan.T_map_scanner_true = rover_.PoseNow();
        scan.stamp = rover_.RoverTime();
        scan.source = "fake";
        rover_.t_s_ += 8.0;
        rover_.scans_[id] = scan;
        rover_.scan_poses_[id] = rover_.PoseNow();
        if (!request_id.empty()) rover_.scan_requests_[request_id] = id;
        ++rover_.scans_taken_;
        (void)noise_seed;
      }
      report.stats = StatsOf(rover_.scans_[id]);
      report.T_map_base_true = rover_.scan_poses_[id];
      if (gate == FakeRover::Gate::kLostAfter) return Lost("AcquireScan");
    }
    if (on_progress) {
      for (double f : {0.0, 0.5, 1.0}) on_progress({f, "scanning", 0.0});
    }
    return report;
  }

  Result<FetchedScan> GetScan(int64_t scan_id, int32_t) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("GetScan");
    if (gate == FakeRover::Gate::kLostBefore || gate == FakeRover::Gate::kLostAfter) {
      return Lost("GetScan");
    }
    if (gate == FakeRover::Gate::kRestart) return Restart("GetScan");
    auto it = rover_.scans_.find(scan_id);
    if (it == rover_.scans_.end()) return NotFound("fake: no scan " + std::to_string(scan_id));
    FetchedScan out;
    out.scan = it->second;
    out.stats = StatsOf(it->second);
    out.chunks = 1;
    return out;
  }

  Result<std::vector<ScanStats>> ListScans() override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    std::vector<ScanStats> out;
    for (const auto& [id, s] : rover_.scans_) out.push_back(StatsOf(s));
    return out;
  }

  Result<MeshBuildReport> BuildMesh(
      const std::string& request_id, const LeaseToken& lease, int64_t scan_id,
      const std::function<void(const ProgressEvent&)>& on_progress) override {
    MeshBuildReport out;
    {
      std::lock_guard<std::mutex> lock(rover_.mutex_);
      const auto gate = rover_.Enter("BuildMesh");
      if (gate == FakeRover::Gate::kLostBefore) return Lost("BuildMesh");
      if (gate == FakeRover::Gate::kRestart) return Restart("BuildMesh");
      TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
      if (rover_.scans_.count(scan_id) == 0) {
        return NotFound("fake: no scan " + std::to_string(scan_id));
      }
      if (rover_.mesh_requests_.insert(request_id).second) rover_.t_s_ += 1.0;
      out.scan_id = scan_id;
      out.vertices = 4;
      out.faces = 2;
      out.frame = "scanner";
      out.T_map_mesh = rover_.scan_poses_[scan_id];
      if (gate == FakeRover::Gate::kLostAfter) return Lost("BuildMesh");
    }
    if (on_progress) on_progress({1.0, "done", 0.0});
    return out;
  }

  Result<FetchedMesh> GetMesh(int64_t scan_id) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("GetMesh");
    if (gate == FakeRover::Gate::kLostBefore || gate == FakeRover::Gate::kLostAfter) {
      return Lost("GetMesh");
    }
    if (gate == FakeRover::Gate::kRestart) return Restart("GetMesh");
    FetchedMesh out;
    if (scan_id > 0) {
      if (rover_.scans_.count(scan_id) == 0) {
        return NotFound("fake: no mesh of scan " + std::to_string(scan_id));
      }
      out.frame = "scanner";
      out.T_map_mesh = rover_.scan_poses_[scan_id];
      out.mesh.vertices = {{4, -2, -1.5}, {9, -2, -1.5}, {9, 2, -1.5}, {4, 2, -1.5}};
      out.mesh.faces = {{0, 1, 2}, {0, 2, 3}};
      return out;
    }
    out.frame = "map";
    out.map_version = rover_.map_version_;
    const int n = 13;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const double x = kWorld_m * i / (n - 1), y = kWorld_m * j / (n - 1);
        out.mesh.vertices.emplace_back(x, y, 0.02 * x + 2.0 * std::sin(0.1 * y));
      }
    }
    for (int j = 0; j + 1 < n; ++j) {
      for (int i = 0; i + 1 < n; ++i) {
        const int a = j * n + i;
        out.mesh.faces.push_back({a, a + 1, a + n + 1});
        out.mesh.faces.push_back({a, a + n + 1, a + n});
      }
    }
    return out;
  }

  Result<MapReport> GetMap() override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    MapReport out;
    out.map_version = rover_.map_version_;
    for (const auto& [id, T] : rover_.scan_poses_) out.scans.push_back({id, T, 2});
    return out;
  }

  Result<LocalizeReport> Localize(const std::string& request_id, const LeaseToken& lease,
                                  int64_t scan_id) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("Localize");
    if (gate == FakeRover::Gate::kLostBefore) return Lost("Localize");
    if (gate == FakeRover::Gate::kRestart) return Restart("Localize");
    TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
    if (rover_.scans_.count(scan_id) == 0) {
      return NotFound("fake: no scan " + std::to_string(scan_id));
    }
    LocalizeReport out;
    const bool first = rover_.localize_requests_.empty();
    if (rover_.localize_requests_.insert(request_id).second) ++rover_.map_version_;
    out.anchored = first;
    out.applied = true;
    out.map_updated = true;
    out.converged = out.healthy = true;
    out.health = "ok";
    out.map_version = rover_.map_version_;
    out.T_map_base = rover_.PoseNow();
    if (gate == FakeRover::Gate::kLostAfter) return Lost("Localize");
    return out;
  }

  Result<std::vector<CostFunctionInfo>> ListCostFunctions() override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("ListCostFunctions");
    if (gate != FakeRover::Gate::kGo) return Lost("ListCostFunctions");
    CostFunctionInfo::Parameter slope{"max_slope_deg", "deg", 25.0, 0.0, 90.0, "hard limit"};
    return std::vector<CostFunctionInfo>{
        {"distance", "length", {slope}},
        {"distance_slope",
         "length + slope",
         {{"slope_weight", "1/rad", 3.0, 0.0, 1000.0, "weight"}, slope}}};
  }

  Result<PlanReport> PlanPath(const PlanRequest& request) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("PlanPath");
    if (gate == FakeRover::Gate::kLostBefore) return Lost("PlanPath");
    if (gate == FakeRover::Gate::kRestart) return Restart("PlanPath");
    auto it = rover_.plan_requests_.find(request.request_id);
    if (!request.request_id.empty() && it != rover_.plan_requests_.end()) {
      if (gate == FakeRover::Gate::kLostAfter) return Lost("PlanPath");
      return rover_.plans_[it->second].report;
    }
    TM_RETURN_IF_ERROR(rover_.CheckLease(request.lease));
    if (request.cost_function != "distance" && request.cost_function != "distance_slope") {
      return InvalidArgument("fake: unknown cost function " + request.cost_function);
    }
    if (request.goal_x_m < 0 || request.goal_x_m > kWorld_m || request.goal_y_m < 0 ||
        request.goal_y_m > kWorld_m) {
      return OutOfRange("fake: goal off the map");
    }
    FakeRover::Plan plan;
    PlanReport& p = plan.report;
    p.plan_id = rover_.next_plan_++;
    p.map_version = rover_.map_version_;
    p.cost_profile = request.cost_function + ":slope_weight=3,max_slope_deg=25";
    p.start_m = {rover_.x_ + rover_.config_.plan_start_offset_m, rover_.y_, 0.0};
    p.goal_m = {request.goal_x_m + rover_.config_.plan_goal_offset_m, request.goal_y_m, 0.0};
    const Eigen::Vector2d a(rover_.x_, rover_.y_), b(request.goal_x_m, request.goal_y_m);
    const double length = (b - a).norm();
    const int n =
        std::max(1, static_cast<int>(std::ceil(length / request.segment_max_length_m - 1e-9)));
    const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
    for (int i = 0; i < n; ++i) {
      SegmentReport s;
      s.index = i;
      const Eigen::Vector2d s0 = a + (b - a) * i / n, s1 = a + (b - a) * (i + 1) / n;
      for (int k = 0; k <= 2; ++k) {
        const Eigen::Vector2d w = s0 + (s1 - s0) * k / 2.0;
        s.waypoints_map.emplace_back(w.x(), w.y(), 0.0);
      }
      s.length_m = length / n;
      s.cost = s.length_m;
      s.max_slope_rad = rover_.config_.segment_slope_rad;
      s.hash = Fnv(p.plan_id, i);
      s.start_pose = {s0.x(), s0.y(), heading};
      s.end_pose = {s1.x(), s1.y(), heading};
      s.status = "planned";
      p.segments.push_back(s);
      if (i == 0) p.waypoints_map.push_back(s.waypoints_map.front());
      p.waypoints_map.push_back(s.waypoints_map.back());
    }
    p.length_m = length;
    p.cost = length;
    p.max_slope_rad = rover_.config_.segment_slope_rad;
    rover_.t_s_ += 1.0;
    ++rover_.plans_made_;
    rover_.plans_[p.plan_id] = plan;
    if (!request.request_id.empty()) rover_.plan_requests_[request.request_id] = p.plan_id;
    if (gate == FakeRover::Gate::kLostAfter) return Lost("PlanPath");
    return p;
  }

  Result<PlanReport> GetPlan(int64_t plan_id) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    auto it = rover_.plans_.find(plan_id);
    if (it == rover_.plans_.end()) return NotFound("fake: no plan " + std::to_string(plan_id));
    PlanReport p = it->second.report;
    for (auto& s : p.segments) {
      if (auto st = it->second.status.find(s.index); st != it->second.status.end()) {
        s.status = st->second;
      }
    }
    return p;
  }

  Result<ApprovalReport> ApproveSegment(const std::string& request_id, const LeaseToken& lease,
                                        int64_t plan_id, int32_t index, uint64_t hash,
                                        double) override {
    return Decide("ApproveSegment", request_id, lease, plan_id, index, hash, kIdentity, "", true);
  }

  Result<ApprovalReport> RejectSegment(const std::string& request_id, const LeaseToken& lease,
                                       int64_t plan_id, int32_t index,
                                       const std::string& reason) override {
    return Decide("RejectSegment", request_id, lease, plan_id, index, 0, kIdentity, reason, false);
  }

  Result<ExecutionReport> ExecuteSegment(
      const std::string& request_id, const LeaseToken& lease, int64_t plan_id, int32_t index,
      uint64_t hash,
      const std::function<bool(const ExecutionProgressReport&)>& on_progress) override {
    ExecutionReport out;
    std::vector<ExecutionProgressReport> progress;
    {
      std::lock_guard<std::mutex> lock(rover_.mutex_);
      const auto gate = rover_.Enter("ExecuteSegment");
      if (gate == FakeRover::Gate::kLostBefore) return Lost("ExecuteSegment");
      if (gate == FakeRover::Gate::kRestart) return Restart("ExecuteSegment");
      auto done = rover_.execution_requests_.find(request_id);
      if (!request_id.empty() && done != rover_.execution_requests_.end()) {
        if (gate == FakeRover::Gate::kLostAfter) return Lost("ExecuteSegment");
        return done->second;  // the replay of the first ExecutionDone
      }
      TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
      auto plan = rover_.plans_.find(plan_id);
      if (plan == rover_.plans_.end()) return NotFound("fake: no plan " + std::to_string(plan_id));
      if (index < 0 || index >= static_cast<int32_t>(plan->second.report.segments.size())) {
        return NotFound("fake: no segment " + std::to_string(index));
      }
      const SegmentReport& seg = plan->second.report.segments[static_cast<size_t>(index)];
      if (plan->second.status[index] != "approved") {
        return FailedPrecondition("fake: segment " + std::to_string(index) + " is unapproved");
      }
      if (hash != seg.hash) return FailedPrecondition("fake: segment hash altered");
      const Eigen::Vector2d a(rover_.x_, rover_.y_), b(seg.end_pose.x(), seg.end_pose.y());
      const double length = (b - a).norm();
      const double duration = length / rover_.config_.speed_mps;
      const int steps = std::max(1, static_cast<int>(duration / rover_.config_.telemetry_dt_s));
      rover_.yaw_ = seg.end_pose.z();
      for (int k = 1; k <= steps; ++k) {
        const Eigen::Vector2d p = a + (b - a) * k / steps;
        rover_.x_ = p.x();
        rover_.y_ = p.y();
        rover_.t_s_ += duration / steps;
        rover_.PushTelemetry(RoverState::kDriving);
        ExecutionProgressReport r;
        r.stamp = rover_.RoverTime();
        r.progress_m = length * k / steps;
        r.length_m = length;
        r.T_map_base_estimated = rover_.PoseNow();
        progress.push_back(r);
      }
      rover_.odometer_ += length;
      rover_.truth_offset_m_ += rover_.config_.drive_error_m;
      plan->second.status[index] = "done";
      ++rover_.executions_;
      out.outcome = "reached";
      out.reached = true;
      out.T_map_base_estimated = rover_.PoseNow();
      out.T_map_base_true =
          MakePose2D(rover_.x_ - rover_.truth_offset_m_ * std::sin(rover_.yaw_),
                     rover_.y_ + rover_.truth_offset_m_ * std::cos(rover_.yaw_), rover_.yaw_, 0.0);
      out.end_error_true_m = rover_.truth_offset_m_;
      out.distance_m = length;
      out.duration_s = duration;
      rover_.t_s_ += 0.1;  // the next sample, standing at the end
      rover_.PushTelemetry(RoverState::kIdle);
      if (!request_id.empty()) rover_.execution_requests_[request_id] = out;
      if (gate == FakeRover::Gate::kLostAfter) return Lost("ExecuteSegment");
    }
    for (const auto& p : progress) {
      if (on_progress) on_progress(p);
    }
    return out;
  }

  Result<RoverStatusReport> GetStatus() override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("GetStatus");
    if (gate == FakeRover::Gate::kLostBefore || gate == FakeRover::Gate::kLostAfter) {
      return Lost("GetStatus");
    }
    if (gate == FakeRover::Gate::kRestart) return Restart("GetStatus");
    RoverStatusReport s;
    s.state = RoverState::kIdle;
    s.stamp = rover_.RoverTime();
    s.lease_held = rover_.lease_held_;
    s.lease_epoch = rover_.epoch_;
    s.T_map_base_estimated = rover_.PoseNow();
    s.T_map_base_true =
        MakePose2D(rover_.x_ - rover_.truth_offset_m_ * std::sin(rover_.yaw_),
                   rover_.y_ + rover_.truth_offset_m_ * std::cos(rover_.yaw_), rover_.yaw_, 0.0);
    s.map_version = rover_.map_version_;
    s.scans = static_cast<int64_t>(rover_.scans_.size());
    s.odometer_m = rover_.odometer_;
    s.caller_name = kIdentity;
    s.caller_role = "operator";
    s.caller_auth = "insecure";
    return s;
  }

  Result<LeaseToken> AcquireLease(const std::string& request_id) override {
    const std::string holder = kIdentity;
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter("AcquireLease");
    if (gate == FakeRover::Gate::kLostBefore) return Lost("AcquireLease");
    if (gate == FakeRover::Gate::kRestart) return Restart("AcquireLease");
    auto it = rover_.lease_requests_.find(request_id);
    if (it != rover_.lease_requests_.end()) return it->second;
    if (rover_.lease_held_) {
      return FailedPrecondition("fake: the lease is held by another client");
    }
    ++rover_.epoch_;
    rover_.lease_ = {"lease-" + std::to_string(rover_.epoch_) + "-" + holder, rover_.epoch_, 10.0};
    rover_.lease_held_ = true;
    rover_.lease_requests_[request_id] = rover_.lease_;
    if (gate == FakeRover::Gate::kLostAfter) return Lost("AcquireLease");
    return rover_.lease_;
  }

  Result<LeaseToken> RenewLease(const LeaseToken& lease) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
    return rover_.lease_;
  }

  Status ReturnLease(const std::string&, const LeaseToken& lease) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
    rover_.lease_held_ = false;
    return Status::Ok();
  }

  Status EmergencyStop(const std::string&, const std::string&) override { return Status::Ok(); }

  Status ClearEmergencyStop(const std::string&, const LeaseToken& lease) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    return rover_.CheckLease(lease);
  }

  Result<std::unique_ptr<TelemetryStream>> StreamTelemetry(double) override {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    auto stream = std::make_shared<FakeRover::Stream>();
    rover_.streams_.push_back(stream);
    return std::unique_ptr<TelemetryStream>(new FakeTelemetryStream(rover_, stream));
  }

  Result<AuditPageReport> ListAudit(int64_t, int32_t) override { return AuditPageReport{}; }

 private:
  Error Lost(const std::string& method) const {
    return Unavailable("fake: " + method + " on " + address_ + ": connection reset");
  }
  Error Restart(const std::string& method) {
    rover_.RestartLocked();
    return Unavailable("fake: " + method + " on " + address_ + ": server restarting");
  }

  Result<ApprovalReport> Decide(const std::string& method, const std::string& request_id,
                                const LeaseToken& lease, int64_t plan_id, int32_t index,
                                uint64_t hash, const std::string& operator_name,
                                const std::string& reason, bool approve) {
    std::lock_guard<std::mutex> lock(rover_.mutex_);
    const auto gate = rover_.Enter(method);
    if (gate == FakeRover::Gate::kLostBefore) return Lost(method);
    if (gate == FakeRover::Gate::kRestart) return Restart(method);
    auto it = rover_.approval_requests_.find(request_id);
    if (!request_id.empty() && it != rover_.approval_requests_.end()) {
      if (gate == FakeRover::Gate::kLostAfter) return Lost(method);
      return it->second;
    }
    TM_RETURN_IF_ERROR(rover_.CheckLease(lease));
    auto plan = rover_.plans_.find(plan_id);
    if (plan == rover_.plans_.end()) return NotFound("fake: no plan " + std::to_string(plan_id));
    const auto& segments = plan->second.report.segments;
    if (index < 0 || index >= static_cast<int32_t>(segments.size())) {
      return NotFound("fake: no segment " + std::to_string(index));
    }
    if (approve && hash != segments[static_cast<size_t>(index)].hash) {
      return FailedPrecondition("fake: segment hash altered");
    }
    if (!plan->second.status[index].empty()) {
      return FailedPrecondition("fake: segment " + std::to_string(index) + " is " +
                                plan->second.status[index]);
    }
    plan->second.status[index] = approve ? "approved" : "rejected";
    ApprovalReport r;
    r.operator_name = operator_name;
    r.decided_at = FromUnixNanos(1'700'000'000'000'000'000);
    r.segment_hash = segments[static_cast<size_t>(index)].hash;
    r.rejection_reason = reason;
    if (!request_id.empty()) rover_.approval_requests_[request_id] = r;
    if (gate == FakeRover::Gate::kLostAfter) return Lost(method);
    return r;
  }

  FakeRover& rover_;
  std::string address_;
};

Result<std::unique_ptr<RoverLink>> FakeRover::Connect(const std::string& address) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refuse_ > 0) {
      --refuse_;
      return Unavailable("fake: rover server " + address + ": no answer");
    }
  }
  return std::unique_ptr<RoverLink>(new FakeRoverLink(*this, address));
}

}  // namespace terramesh::test
