#include "rover_server/core/rover.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/localization/global_localizer.hpp"
#include "common/planning/planner.hpp"

namespace terramesh::rover {
namespace {

// How far the start of a plan may move off an impassable face under the rover (Rover::Plan).
constexpr double kStartEscapeRadiusM = 1.0;

double WallSeconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string Fixed(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

guidance::Pose2 Pose2Of(const Pose3& T) {
  return {T.translation().x(), T.translation().y(), YawOf(T)};
}

size_t ScanBytes(const Scan& scan) {
  return sizeof(Scan) + scan.points_scanner.size() * sizeof(Eigen::Vector3d) +
         (scan.row.size() + scan.col.size()) * sizeof(int32_t) +
         scan.intensity.size() * sizeof(float) + scan.time_offset_s.size() * sizeof(double);
}

size_t MeshBytes(const TriangleMesh& mesh) {
  return sizeof(TriangleMesh) + mesh.vertices.size() * sizeof(Eigen::Vector3d) +
         mesh.faces.size() * sizeof(Face) + mesh.face_source.size() * sizeof(int32_t);
}

std::string Mebibytes(size_t bytes) {
  return Fixed(static_cast<double>(bytes) / (1 << 20), 1) + " MiB";
}

Error Discarded(const char* what) {
  return Error{ErrorCode::kDeadlineExceeded,
               std::string(what) +
                   ": the call was cancelled or its deadline passed; the "
                   "result is not kept"};
}

}  // namespace

uint64_t Rover::DerivedNoiseSeed(uint64_t world_seed, int64_t scan_id) {
  // SplitMix64 (Steele, Lea & Flood 2014) of the pair.
  uint64_t z = world_seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(scan_id);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return z == 0 ? 1 : z;
}

Rover::Rover(std::unique_ptr<LidarDriver> lidar, const Pose3& T_map_base, uint64_t world_seed,
             const RoverConfig& config)
    : lidar_(std::move(lidar)),
      world_seed_(world_seed),
      config_(config),
      wall_(DefaultWallClock()),
      leases_(config_.lease, wall_),
      plans_(wall_),
      audit_(config_.audit_records_kept),
      T_map_base_fixed_(T_map_base) {
  TM_CHECK(lidar_ != nullptr);
  machine_.SetListener([this](RoverState from, RoverState to, const std::string& why) {
    AddEvent("state",
             std::string(ToString(from)) + " -> " + std::string(ToString(to)) +
                 (why.empty() ? "" : ": " + why),
             from, to);
    { std::lock_guard lock(mutex_); }
    activity_done_.notify_all();
  });
  sampling_ = true;
  sampler_ = std::thread([this] { SamplerLoop(); });
}

Rover::Rover(RoverParts parts)
    : lidar_(std::move(parts.lidar)),
      imu_(std::move(parts.imu)),
      wheels_(std::move(parts.wheels)),
      compass_(std::move(parts.compass)),
      drive_(std::move(parts.drive)),
      world_(std::move(parts.world)),
      map_(std::move(parts.map)),
      world_seed_(parts.world_seed),
      config_(parts.config),
      wall_(parts.wall ? *parts.wall : DefaultWallClock()),
      leases_(config_.lease, wall_),
      plans_(wall_),
      audit_(config_.audit_records_kept),
      hub_(config_.control.lockstep),
      T_map_base_fixed_(parts.T_map_base_start) {
  TM_CHECK(lidar_ && imu_ && wheels_ && compass_ && drive_ && map_);
  machine_.SetListener([this](RoverState from, RoverState to, const std::string& why) {
    AddEvent("state",
             std::string(ToString(from)) + " -> " + std::string(ToString(to)) +
                 (why.empty() ? "" : ": " + why),
             from, to);
    { std::lock_guard lock(mutex_); }
    activity_done_.notify_all();
    std::function<void()> health;
    {
      std::lock_guard lock(mutex_);
      health = health_listener_;
    }
    if (health) health();
  });
  ControlDrivers drivers{imu_.get(), wheels_.get(), compass_.get(), drive_.get(), world_.get()};
  loop_ = std::make_unique<ControlLoop>(config_.control, drivers, parts.T_map_base_start, wall_);
  loop_->SetFaultListener([this](std::optional<std::string> fault) {
    {
      std::lock_guard lock(mutex_);
      fault_ = fault.value_or("");
    }
    AddEvent("fault", fault ? "sensor fault: " + *fault : "sensors healthy again");
    machine_.SetFault(fault);
  });
  loop_->SetDoneListener(
      [this](const Execution& e, const ExecutionResult& r) { OnExecutionDone(e, r); });
  if (config_.control.lockstep) {
    // Telemetry on rover time: every step at the highest client rate, and once more when the
    // loop stands still (so a reader can tell it has everything up to now). A lossless reader
    // is waited for, at most 5 s of wall time.
    const int64_t every = std::max<int64_t>(
        1, std::llround(config_.control.control_rate_hz / TelemetryHub::kMaxRateHz));
    loop_->SetStepListener([this, every](const ControlSnapshot& snap, bool idle) {
      if (!idle) step_state_ = machine_.state();
      if (!idle && snap.steps % every != 0) return;
      if (hub_.subscribers() == 0) return;
      hub_.WaitForLosslessRoom(std::chrono::seconds(5));
      hub_.Publish(SampleOf(snap, step_state_), /*force=*/idle);
    });
    loop_->Start();
    // The sensors start and the odometry takes its first attitude from gravity.
    loop_->AdvanceFor(config_.lockstep_warmup_s);
    return;
  }
  loop_->Start();
  sampling_ = true;
  sampler_ = std::thread([this] { SamplerLoop(); });
}

Rover::~Rover() {
  sampling_ = false;
  if (sampler_.joinable()) sampler_.join();
  hub_.CloseAll();
  if (loop_) loop_->Stop();
  // The listeners reach into this object: the loop must be gone before the members are.
  loop_.reset();
}

void Rover::SetHealthListener(std::function<void()> listener) {
  std::lock_guard lock(mutex_);
  health_listener_ = std::move(listener);
}

double Rover::Now() const { return loop_ ? loop_->Now() : 0.0; }

double Rover::time_scale() const {
  if (!loop_) return 1.0;
  return config_.control.lockstep ? 0.0 : config_.control.time_scale;
}

Pose3 Rover::T_map_base() const {
  if (world_) return world_->T_map_base_true();
  std::lock_guard lock(mutex_);
  return T_map_base_fixed_;
}

void Rover::NoteClientActivity() {
  if (loop_) loop_->NoteClientActivity();
}

Status Rover::RequireMotion(const char* what) const {
  if (!loop_ || !map_) {
    return FailedPrecondition(std::string(what) +
                              ": this rover has no motion sensors, drive or map (scan-only)");
  }
  return Status::Ok();
}

void Rover::AddEvent(const std::string& kind, const std::string& message, RoverState from,
                     RoverState to) {
  AddEventAt(Now(), kind, message, from, to);
}

void Rover::AddEventAt(double t_s, const std::string& kind, const std::string& message,
                       RoverState from, RoverState to) {
  RoverEventRecord e;
  e.stamp = FromUnixNanos(0) + FromSeconds(t_s);
  e.kind = kind;
  e.from = from;
  e.to = to;
  e.message = message;
  {
    std::lock_guard lock(mutex_);
    e.sequence = next_event_++;
    events_.push_back(e);
    while (events_.size() > config_.events_kept) events_.pop_front();
  }
  hub_.PublishEvent(e);
}

std::vector<RoverEventRecord> Rover::Events() const {
  std::lock_guard lock(mutex_);
  return {events_.begin(), events_.end()};
}

Result<StateMachine::Guard> Rover::BeginActivity(Activity activity, const std::string& what) {
  const auto deadline = std::chrono::steady_clock::now() + kBusyWait;
  while (true) {
    auto guard = machine_.Begin(activity, what);
    // Only another activity is waited for; a latched E-stop or a fault refuses at once, and so
    // does a drive (it lasts minutes).
    const auto running = machine_.activity();
    if (guard.ok() || !running || *running == Activity::kDrive || machine_.estopped()) {
      return guard;
    }
    std::unique_lock lock(mutex_);
    if (activity_done_.wait_until(lock, deadline, [&] { return !machine_.activity(); })) continue;
    lock.unlock();
    return machine_.Begin(activity, what);
  }
}

// --- Scans ------------------------------------------------------------------------------------

Result<KeptScan> Rover::AcquireScan(const Lease& lease, uint64_t noise_seed,
                                    const std::function<bool(double)>& progress) {
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  auto guard = BeginActivity(Activity::kScan, "a scan");
  if (!guard.ok()) return guard.error();
  int64_t id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_id_++;  // reserved; a cancelled scan leaves the id unused
  }
  const Pose3 T_true = T_map_base();
  Pose3 T_est = T_true;
  double odometer = 0.0;
  if (loop_) {
    const ControlSnapshot s = loop_->Snapshot();
    T_est = s.estimate.T_map_base;
    odometer = s.odometer_m;
  }
  const uint64_t seed = noise_seed != 0 ? noise_seed : DerivedNoiseSeed(world_seed_, id);
  const auto start = std::chrono::steady_clock::now();
  const double stamp_s = Now();
  auto scan = lidar_->Acquire(T_true, seed, progress);
  const double compute_s = WallSeconds(start);
  if (!scan.ok()) return scan.error();
  // Lockstep: the rover stands for the scanner's acquisition time.
  if (loop_) loop_->AdvanceFor(scan->acquisition_duration_s);
  scan->id = id;
  if (loop_) {
    scan->stamp = FromUnixNanos(0) + FromSeconds(stamp_s);
    if (!lidar_->RecordedPoses()) scan->T_map_scanner_estimated = T_est * lidar_->T_base_scanner();
  }
  KeptScan kept;
  kept.stats = StatsWithCrc(*scan);
  kept.scan = std::make_shared<const Scan>(std::move(scan).value());
  kept.noise_seed = seed;
  kept.T_map_base = T_true;
  kept.compute_s = compute_s;
  kept.T_map_base_estimated = T_est;
  kept.odometer_m = odometer;
  kept.bytes = ScanBytes(*kept.scan);
  {
    std::lock_guard lock(mutex_);
    scans_.emplace(id, kept);
    store_bytes_ += kept.bytes;
    EvictLocked(id);
  }
  AddEvent("scan",
           "scan " + std::to_string(id) + ": " + std::to_string(kept.stats.points) + " points");
  return kept;
}

Result<KeptScan> Rover::GetScan(int64_t scan_id) const {
  std::lock_guard lock(mutex_);
  auto it = scans_.find(scan_id);
  if (it == scans_.end()) {
    if (scan_id > 0 && scan_id <= evicted_up_to_ && scan_id < next_id_) {
      return NotFound("scan_id: scan " + std::to_string(scan_id) +
                      " was evicted to keep the rover's store within " +
                      Mebibytes(config_.store_max_bytes) + " (the map keeps what it holds)");
    }
    return NotFound("scan_id: no scan " + std::to_string(scan_id) + " on this rover (" +
                    std::to_string(scans_.size()) + " kept)");
  }
  return it->second;
}

std::vector<KeptScan> Rover::ListScans() const {
  std::lock_guard lock(mutex_);
  std::vector<KeptScan> out;
  out.reserve(scans_.size());
  for (const auto& [id, kept] : scans_) out.push_back(kept);
  return out;
}

Result<KeptMesh> Rover::BuildMesh(const Lease& lease, int64_t scan_id,
                                  const BuildMeshOptions& options,
                                  const std::function<bool()>& keep,
                                  const terrain::MeshStageCallback& on_stage) {
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"cv_threshold_pct", options.cv_threshold_pct},
        {"max_perimeter_m", options.max_perimeter_m}}) {
    if (!std::isfinite(v) || v < 0.0) {
      return InvalidArgument(std::string(name) + ": " + std::to_string(v) +
                             " (expected 0 for the default, or > 0)");
    }
  }
  auto kept = GetScan(scan_id);
  if (!kept.ok()) return kept.error();
  auto guard = BeginActivity(Activity::kMesh, "meshing scan " + std::to_string(scan_id));
  if (!guard.ok()) return guard.error();
  if (loop_) loop_->AdvanceFor(config_.lockstep_mesh_s);  // lockstep: the rover stands meanwhile
  terrain::TerrainMeshConfig config = config_.mesh;
  config.map_frame = false;
  config.decimate = !options.skip_decimation;
  config.keep_full_mesh = config.decimate;
  if (options.cv_threshold_pct > 0.0) config.shadow.cv_threshold_percent = options.cv_threshold_pct;
  if (options.max_perimeter_m > 0.0) config.shadow.max_perimeter_m = options.max_perimeter_m;
  auto built = terrain::BuildTerrainMesh(
      *kept->scan, config, [&](std::string_view stage, double fraction, double elapsed_s) {
        if (keep && !keep()) return false;  // the call went away: stop between stages
        return !on_stage || on_stage(stage, fraction, elapsed_s);
      });
  if (!built.ok()) {
    if (keep && !keep()) return Discarded("BuildMesh");
    return Error{built.error().code,
                 "scan " + std::to_string(scan_id) + ": meshing: " + built.error().message};
  }
  if (keep && !keep()) return Discarded("BuildMesh");
  KeptMesh mesh;
  mesh.scan_id = scan_id;
  mesh.points = built->points;
  mesh.delaunay_triangles = built->delaunay_triangles;
  mesh.removed_cv = built->removed_cv;
  mesh.removed_perimeter = built->removed_perimeter;
  mesh.filtered_triangles = built->filtered_triangles;
  mesh.decimated_triangles = static_cast<int64_t>(built->mesh.faces.size());
  mesh.cv_threshold_pct = built->thresholds.cv_percent;
  mesh.max_perimeter_m = built->thresholds.max_perimeter_m;
  mesh.times = built->times;
  mesh.mesh = std::make_shared<const TriangleMesh>(std::move(built->mesh));
  if (config.decimate) {
    TriangleMesh full = std::move(built->full_mesh);
    RemoveUnreferencedVertices(full);
    if (full.face_source.size() != full.faces.size()) {
      full.face_source.assign(full.faces.size(), static_cast<int32_t>(scan_id));
    }
    mesh.map_mesh = std::make_shared<const TriangleMesh>(std::move(full));
  } else {
    mesh.map_mesh = mesh.mesh;
  }
  mesh.bytes = MeshBytes(*mesh.mesh) + (mesh.map_mesh != mesh.mesh ? MeshBytes(*mesh.map_mesh) : 0);
  {
    std::lock_guard lock(mutex_);
    if (scans_.count(scan_id) != 0) {  // not evicted while it was meshed
      if (auto old = meshes_.find(scan_id); old != meshes_.end()) store_bytes_ -= old->second.bytes;
      meshes_[scan_id] = mesh;
      store_bytes_ += mesh.bytes;
      EvictLocked(scan_id);
    }
  }
  AddEvent("mesh", "scan " + std::to_string(scan_id) +
                       " meshed: " + std::to_string(mesh.decimated_triangles) + " triangles");
  return mesh;
}

void Rover::EvictLocked(int64_t keep_id) {
  while (store_bytes_ > config_.store_max_bytes && !scans_.empty()) {
    auto oldest = scans_.begin();
    if (oldest->first == keep_id) break;  // the newest alone is over the budget: keep it
    store_bytes_ -= oldest->second.bytes;
    if (auto m = meshes_.find(oldest->first); m != meshes_.end()) {
      store_bytes_ -= m->second.bytes;
      meshes_.erase(m);
    }
    evicted_up_to_ = std::max(evicted_up_to_, oldest->first);
    scans_.erase(oldest);
  }
}

Result<KeptMesh> Rover::GetMesh(int64_t scan_id) const {
  std::lock_guard lock(mutex_);
  auto it = meshes_.find(scan_id);
  if (it == meshes_.end()) {
    return NotFound("scan_id: scan " + std::to_string(scan_id) +
                    " has no mesh (BuildMesh it first; " + std::to_string(meshes_.size()) +
                    " meshes kept)");
  }
  return it->second;
}

Result<std::pair<TriangleMesh, int64_t>> Rover::CompositeMesh() const {
  if (!map_) return NotFound("composite_map: this rover has no map (scan-only)");
  return map_->CompositeMesh();
}

Result<MapSummary> Rover::Map() const {
  if (!map_) return NotFound("this rover has no map (scan-only)");
  return map_->Summary();
}

// --- Localisation -----------------------------------------------------------------------------

Result<LocalizeOutcome> Rover::Localize(const Lease& lease, int64_t scan_id,
                                        const LocalizeOptions& options,
                                        const std::function<bool()>& keep) {
  TM_RETURN_IF_ERROR(RequireMotion("Localize"));
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  if (lost_.load()) {
    return FailedPrecondition("the rover is lost: no pose prior for scan-to-map; GlobalLocalize");
  }
  auto kept = GetScan(scan_id);
  if (!kept.ok()) return kept.error();
  std::optional<KeptMesh> mesh;
  if (auto m = GetMesh(scan_id); m.ok()) mesh = *m;
  if (!mesh && !options.skip_map_update && !options.dry_run) return GetMesh(scan_id).error();
  auto guard = BeginActivity(Activity::kLocalize, "localising scan " + std::to_string(scan_id));
  if (!guard.ok()) return guard.error();
  loop_->AdvanceFor(config_.lockstep_localize_s);
  const auto start = std::chrono::steady_clock::now();
  const ControlSnapshot now = loop_->Snapshot();
  const double moved = now.odometer_m - kept->odometer_m;
  if (moved > 0.05) {
    return FailedPrecondition("scan " + std::to_string(scan_id) + " was taken " + Fixed(moved, 2) +
                              " m ago (the rover moved since): scan again");
  }
  LocalizeOutcome out;
  out.T_map_scanner_odometry = kept->scan->T_map_scanner_estimated;
  out.T_map_scanner = out.T_map_scanner_odometry;
  out.T_map_base = now.estimate.T_map_base;
  const localization::MapIndex* index = nullptr;
  if (config_.localize_against == RoverConfig::LocalizeTarget::kComposite) {
    auto composite = map_->CompositeIndex();
    if (!composite.ok()) return composite.error();
    index = *composite;
  } else if (config_.localize_against == RoverConfig::LocalizeTarget::kPrior) {
    auto prior = map_->PriorIndex();
    if (!prior.ok()) return prior.error();
    index = *prior;
  } else if (map_->has_scans()) {
    index = map_->index();
  }
  if (index == nullptr) {
    out.anchored = true;
    out.healthy = true;
    out.health = "the map was empty: the scan anchors it at its odometry pose";
  } else {
    std::vector<Eigen::Vector3d> points;
    const size_t stride = std::max<size_t>(1, config_.localization.scan_stride);
    for (size_t i = 0; i < kept->scan->points_scanner.size(); i += stride) {
      points.push_back(kept->scan->points_scanner[i]);
    }
    localization::LocalizationConfig lc = config_.localization;
    lc.scan_stride = 1;
    auto result = localization::LocalizeScan(points, out.T_map_scanner_odometry, *index, lc);
    if (!result.ok()) {
      return Error{result.error().code,
                   "scan " + std::to_string(scan_id) + ": localisation: " + result.error().message};
    }
    out.T_map_scanner = result->T_map_scanner;
    out.icp_converged = result->icp.converged;
    out.icp_iterations = result->icp.iterations;
    out.icp_inliers = result->icp.inliers;
    out.icp_inlier_ratio = result->icp.inlier_ratio;
    out.icp_rms_m = result->icp.rms_m;
    out.submap_points = result->submap_points;
    for (int32_t s : result->scans_seen) out.scans_seen.push_back(s);
    double since = 0.0;
    {
      std::lock_guard lock(mutex_);
      since = std::max(0.0, now.odometer_m - odometer_at_fix_);
    }
    const localization::FixVerdict verdict = localization::EvaluateFix(
        *result, {kept->T_map_base_estimated, now.estimate.covariance}, since, config_.fix_gate);
    out.T_map_scanner = verdict.T_map_scanner;
    out.healthy = verdict.accepted;
    out.health = verdict.summary;
    out.verdict = verdict;
  }
  out.correction_m = out.T_map_scanner.translation() - out.T_map_scanner_odometry.translation();
  out.correction_yaw_rad = WrapAngle(YawOf(out.T_map_scanner) - YawOf(out.T_map_scanner_odometry));
  if (kept->scan->T_map_scanner_true) {
    out.has_true_pose = true;
    out.position_error_m =
        (out.T_map_scanner.translation() - kept->scan->T_map_scanner_true->translation()).norm();
    out.yaw_error_rad =
        WrapAngle(YawOf(out.T_map_scanner) - YawOf(*kept->scan->T_map_scanner_true));
  }
  if (keep && !keep()) return Discarded("Localize");
  if (out.healthy && !options.dry_run) {
    if (!out.anchored) {
      const Pose3 corrected = out.verdict->delta * now.estimate.T_map_base;
      TM_RETURN_IF_ERROR(loop_->CorrectPose(corrected, out.verdict->keep, out.verdict->added));
      out.T_map_base = corrected;
      out.applied = true;
    }
    {
      std::lock_guard lock(mutex_);
      pose_source_ = (out.anchored ? "anchor scan " : "localize scan ") + std::to_string(scan_id);
      odometer_at_fix_ = now.odometer_m;
      if (out.verdict) {
        fix_sigma_position_m_ = out.verdict->position_sigma_m;
        fix_sigma_yaw_rad_ = out.verdict->yaw_sigma_rad;
        fix_free_axes_ = out.verdict->free_axes;
      }
    }
    if (!options.skip_map_update && mesh) {
      auto added = map_->AddScan(scan_id, *mesh->map_mesh, out.T_map_scanner);
      if (!added.ok()) return added.error();
      out.map_updated = true;
    }
  }
  out.map_version = map_->version();
  out.compute_s = WallSeconds(start);
  AddEvent("localize", "scan " + std::to_string(scan_id) + ": " + out.health + "; correction " +
                           Fixed(out.correction_m.norm(), 3) + " m, " +
                           Fixed(RadToDeg(out.correction_yaw_rad), 2) + " deg" +
                           (out.applied ? " (applied)" : "") +
                           (out.map_updated ? ", map updated" : ""));
  guard->Release();
  RefreshPlanPending();
  return out;
}

Result<LocalizeOutcome> Rover::GlobalLocalize(const Lease& lease, int64_t scan_id, bool dry_run,
                                              uint64_t seed, const std::function<bool()>& keep) {
  TM_RETURN_IF_ERROR(RequireMotion("GlobalLocalize"));
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  auto kept = GetScan(scan_id);
  if (!kept.ok()) return kept.error();
  // A global fix sets the pose the rover had when it took the scan: only a scan taken where it
  // stands now may set where it is (lost or not).
  if (const double moved = loop_->Snapshot().odometer_m - kept->odometer_m; moved > 0.05) {
    return FailedPrecondition("scan " + std::to_string(scan_id) + " was taken " + Fixed(moved, 2) +
                              " m ago (the rover moved since): scan again where it stands");
  }
  if (!map_->has_scans()) {
    return FailedPrecondition("GlobalLocalize: the map holds no scan meshes to match against");
  }
  auto guard =
      BeginActivity(Activity::kLocalize, "global localisation of scan " + std::to_string(scan_id));
  if (!guard.ok()) return guard.error();
  loop_->AdvanceFor(config_.lockstep_localize_s);
  const auto start = std::chrono::steady_clock::now();
  localization::GlobalLocalizationConfig gc;
  gc.seed = seed == 0 ? 1 : seed;
  auto cloud = localization::MapFeatureCloud(map_->scan_map(), gc.features);
  if (!cloud.ok()) return cloud.error();
  auto localizer = localization::GlobalLocalizer::Build(*cloud, gc);
  if (!localizer.ok()) return localizer.error();
  auto result = localizer->Localize(kept->scan->points_scanner);
  if (!result.ok()) return result.error();
  LocalizeOutcome out;
  out.T_map_scanner_odometry = kept->scan->T_map_scanner_estimated;
  out.T_map_scanner = result->T_map_scanner;
  out.verified_fraction = result->verified_fraction;
  out.icp_converged = result->icp.converged;
  out.icp_iterations = result->icp.iterations;
  out.icp_inliers = result->icp.inliers;
  out.icp_inlier_ratio = result->icp.inlier_ratio;
  out.icp_rms_m = result->icp.rms_m;
  out.healthy = result->found;
  out.health = result->found ? "found: " + Fixed(100 * result->verified_fraction, 1) +
                                   " % of the scan on the map"
                             : "not found";
  out.correction_m = out.T_map_scanner.translation() - out.T_map_scanner_odometry.translation();
  out.correction_yaw_rad = WrapAngle(YawOf(out.T_map_scanner) - YawOf(out.T_map_scanner_odometry));
  if (kept->scan->T_map_scanner_true) {
    out.has_true_pose = true;
    out.position_error_m =
        (out.T_map_scanner.translation() - kept->scan->T_map_scanner_true->translation()).norm();
    out.yaw_error_rad =
        WrapAngle(YawOf(out.T_map_scanner) - YawOf(*kept->scan->T_map_scanner_true));
  }
  out.compute_s = WallSeconds(start);
  out.map_version = map_->version();
  if (!result->found) {
    return NotFound("GlobalLocalize: no pose hypothesis passed verification (best " +
                    Fixed(100 * result->verified_fraction, 1) + " % of scan " +
                    std::to_string(scan_id) + " on the map)");
  }
  if (keep && !keep()) return Discarded("GlobalLocalize");
  const Pose3 T_base = out.T_map_scanner * lidar_->T_base_scanner().inverse();
  out.T_map_base = T_base;
  if (!dry_run) {
    // Checked again at the moment of applying: the rover must not have moved during the search.
    if (const double moved = loop_->Snapshot().odometer_m - kept->odometer_m; moved > 0.05) {
      return FailedPrecondition("scan " + std::to_string(scan_id) + ": the rover moved " +
                                Fixed(moved, 2) + " m during the global localisation");
    }
    TM_RETURN_IF_ERROR(
        loop_->CorrectPose(T_base, config_.fix_position_sigma_m, config_.fix_yaw_sigma_rad));
    out.applied = true;
    lost_ = false;
    std::lock_guard lock(mutex_);
    pose_source_ = "global scan " + std::to_string(scan_id);
    odometer_at_fix_ = loop_->Snapshot().odometer_m;
    fix_sigma_position_m_ = config_.fix_position_sigma_m;
    fix_sigma_yaw_rad_ = config_.fix_yaw_sigma_rad;
    fix_free_axes_.clear();
  }
  AddEvent("localize", "global localisation of scan " + std::to_string(scan_id) + ": " +
                           out.health + (out.applied ? " (applied)" : ""));
  return out;
}

Result<Rover::SurveyResult> Rover::Survey(const Lease& lease, const std::function<bool()>& keep) {
  SurveyResult out;
  auto scan = AcquireScan(lease, 0, [&](double) { return !keep || keep(); });
  if (!scan.ok()) return scan.error();
  out.scan_id = scan->stats.scan_id;
  auto mesh = BuildMesh(lease, out.scan_id, {}, keep);
  if (!mesh.ok()) return mesh.error();
  out.mesh_faces = static_cast<int64_t>(mesh->mesh->faces.size());
  auto fix = Localize(lease, out.scan_id, {}, keep);
  if (!fix.ok()) return fix.error();
  out.fix = *fix;
  return out;
}

PoseReport Rover::Pose() const {
  PoseReport p;
  if (!loop_) {
    p.T_map_base = T_map_base();
    p.T_map_base_true = p.T_map_base;
    p.source = "fixed";
    return p;
  }
  const ControlSnapshot s = loop_->Snapshot();
  p.t_s = s.t_s;
  p.T_map_base = s.estimate.T_map_base;
  p.covariance = s.estimate.covariance;
  p.T_map_base_true = s.T_map_base_true;
  p.lost = lost_.load();
  std::lock_guard lock(mutex_);
  p.source = pose_source_ + (s.odometer_m - odometer_at_fix_ > 1e-3 ? " + odometry" : "");
  p.distance_since_fix_m = s.odometer_m - odometer_at_fix_;
  return p;
}

// --- Planning ---------------------------------------------------------------------------------

Result<KeptPlan> Rover::PlanPath(const Lease& lease, const api::Principal& by,
                                 const PlanOptions& options, const std::function<bool()>& keep) {
  TM_RETURN_IF_ERROR(RequireMotion("PlanPath"));
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  if (!std::isfinite(options.goal_x_m)) {
    return InvalidArgument("goal_x_m: " + std::to_string(options.goal_x_m) + " is not finite");
  }
  if (!std::isfinite(options.goal_y_m)) {
    return InvalidArgument("goal_y_m: " + std::to_string(options.goal_y_m) + " is not finite");
  }
  if (options.goal_z_m && !std::isfinite(*options.goal_z_m)) {
    return InvalidArgument("goal_z_m: not finite");
  }
  for (const auto& [name, v] : options.parameters) {
    if (!std::isfinite(v)) return InvalidArgument("parameters[" + name + "]: not finite");
  }
  planning::SegmentConfig segments;
  if (options.segment_min_length_m > 0.0) segments.min_length_m = options.segment_min_length_m;
  if (options.segment_max_length_m > 0.0) segments.max_length_m = options.segment_max_length_m;
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"segment_min_length_m", options.segment_min_length_m},
        {"segment_max_length_m", options.segment_max_length_m}}) {
    if (!std::isfinite(v) || v < 0.0 || (v > 0.0 && v < config_.min_segment_length_m)) {
      return InvalidArgument(std::string(name) + ": " + std::to_string(v) + " (expected 0 for " +
                             "the default, or at least " + Fixed(config_.min_segment_length_m, 1) +
                             " m)");
    }
  }
  segments.max_segments = config_.max_plan_segments;
  if (Status s = segments.Validate(); !s.ok()) {
    return InvalidArgument("segment lengths: " + s.error().message);
  }
  auto profile = planning::MakeCostProfile(options.cost_function, options.parameters);
  if (!profile.ok()) {
    return Error{profile.error().code, "cost_function: " + profile.error().message};
  }
  if (lost_.load()) return FailedPrecondition("the rover is lost: GlobalLocalize before planning");
  auto guard = BeginActivity(Activity::kPlan, "planning to (" + Fixed(options.goal_x_m, 1) + ", " +
                                                  Fixed(options.goal_y_m, 1) + ")");
  if (!guard.ok()) return guard.error();
  loop_->AdvanceFor(config_.lockstep_plan_s);
  const auto start = std::chrono::steady_clock::now();
  const int64_t version = map_->version();
  auto planner = map_->Planner();
  if (!planner.ok()) return planner.error();
  const ControlSnapshot now = loop_->Snapshot();
  planning::PlanRequest request;
  request.start_x_m = now.estimate.T_map_base.translation().x();
  request.start_y_m = now.estimate.T_map_base.translation().y();
  request.start_z_m = now.estimate.T_map_base.translation().z();
  request.goal_x_m = options.goal_x_m;
  request.goal_y_m = options.goal_y_m;
  request.goal_z_m = options.goal_z_m;
  request.algorithm = options.algorithm;
  request.simplify = !options.skip_simplification;
  request.segments = segments;
  // The rover stands where it stands: when its own scans leave a sliver of unseen or shadowed
  // ground under it (an impassable face), the plan may begin at the nearest passable face
  // within a metre (docs/api.md, PlanPath).
  request.start_escape_radius_m = kStartEscapeRadiusM;
  auto result = (*planner)->Plan(*profile, request);
  if (!result.ok()) return result.error();
  if (keep && !keep()) return Discarded("PlanPath");
  if (result->segments.empty()) {
    return InvalidArgument("goal (" + Fixed(options.goal_x_m, 2) + ", " +
                           Fixed(options.goal_y_m, 2) + ") is where the rover stands (a " +
                           Fixed(result->length_m, 2) + " m path): there is nothing to drive");
  }
  KeptPlan plan;
  plan.map_version = version;
  plan.cost_profile = result->cost_profile;
  plan.start = Pose2Of(now.estimate.T_map_base);
  plan.start_z_m = now.estimate.T_map_base.translation().z();
  plan.goal = result->goal.point;
  for (const auto& w : result->waypoints) plan.waypoints.push_back(w.point);
  for (const auto& w : result->raw_waypoints) plan.raw_waypoints.push_back(w.point);
  guidance::Pose2 segment_start = plan.start;
  for (const planning::PathSegment& s : result->segments) {
    PlannedSegment p;
    p.index = s.index;
    p.waypoints = s.waypoints;
    p.length_m = s.length_m;
    p.cost = s.cost;
    p.max_slope_rad = s.max_slope_rad;
    p.start = segment_start;
    p.end = {s.end_x_m, s.end_y_m, s.end_yaw_rad};
    p.end_z_m = s.end_z_m;
    segment_start = p.end;
    plan.segments.push_back(p);
  }
  plan.length_m = result->length_m;
  plan.raw_length_m = result->raw_length_m;
  plan.cost = result->cost;
  plan.max_slope_rad = result->max_slope_rad;
  plan.nodes_expanded = result->nodes_expanded;
  plan.map_faces = (*planner)->graph().face_count();
  plan.compute_s = WallSeconds(start);
  plan.algorithm = options.algorithm;
  plan.direction = result->direction;
  plan.planned_at = FromUnixNanos(0) + FromSeconds(now.t_s);
  plan.planned_by = by.name;
  plan.two_person_rule = options.two_person_rule;
  KeptPlan kept = plans_.Add(std::move(plan));
  AddEvent("plan", "plan " + std::to_string(kept.plan_id) + ": " + Fixed(kept.length_m, 1) +
                       " m in " + std::to_string(kept.segments.size()) + " segments (" +
                       kept.cost_profile + ") by " + by.name +
                       (kept.two_person_rule ? ", two-person rule" : "") +
                       (result->start_escape_m > 0.0
                            ? "; it begins " + Fixed(result->start_escape_m, 2) +
                                  " m away, off the face under the rover (impassable or shut in by "
                                  "impassable ground)"
                            : std::string()));
  guard->Release();
  RefreshPlanPending();
  return kept;
}

Result<KeptPlan> Rover::GetPlan(int64_t plan_id) const { return plans_.Get(plan_id); }

void Rover::RefreshPlanPending() {
  bool pending = plans_.CurrentPlanPending();
  if (pending && map_) {
    auto plan = plans_.Get(0);
    pending = plan.ok() && plan->map_version == map_->version();
  }
  machine_.SetPlanPending(pending);
}

// --- Approvals and execution ----------------------------------------------------------------

Status Rover::CheckApprover(const Lease& lease, const api::Principal& by, int64_t plan_id,
                            const char* what) const {
  auto plan = plans_.Get(plan_id);
  if (plan.ok() && plan->two_person_rule) {
    if (by.name == plan->planned_by) {
      return PermissionDenied(std::string(what) + ": plan " + std::to_string(plan->plan_id) +
                              " is under the two-person rule: " + by.name +
                              " planned it, so another operator must decide on its segments");
    }
    return Status::Ok();  // the second approver holds no lease
  }
  return leases_.Check(lease);
}

Result<ApprovalRecord> Rover::ApproveSegment(const Lease& lease, const api::Principal& by,
                                             int64_t plan_id, int32_t index, uint64_t hash,
                                             double valid_for_s) {
  TM_RETURN_IF_ERROR(CheckApprover(lease, by, plan_id, "ApproveSegment"));
  if (const localization::LocalizationHealth h = GetLocalizationHealth(); !h.ok) {
    AddEvent("approval", "approval of segment " + std::to_string(index) + " of plan " +
                             std::to_string(plan_id) + " refused: " + h.reason);
    return FailedPrecondition("localisation health: " + h.reason + ": Localize before approving");
  }
  auto a = plans_.Approve(plan_id, index, hash, by.name, valid_for_s);
  if (a.ok()) {
    AddEvent("approval", "segment " + std::to_string(index) + " of plan " +
                             std::to_string(plan_id) + " approved by " + by.name + " for " +
                             Fixed(valid_for_s, 0) + " s");
  }
  return a;
}

Result<ApprovalRecord> Rover::RejectSegment(const Lease& lease, const api::Principal& by,
                                            int64_t plan_id, int32_t index,
                                            const std::string& reason) {
  TM_RETURN_IF_ERROR(CheckApprover(lease, by, plan_id, "RejectSegment"));
  auto r = plans_.Reject(plan_id, index, by.name, reason);
  if (r.ok()) {
    AddEvent("approval", "segment " + std::to_string(index) + " of plan " +
                             std::to_string(plan_id) + " rejected by " + by.name + ": " + reason);
    RefreshPlanPending();
  }
  return r;
}

Result<std::shared_ptr<Execution>> Rover::ExecuteSegment(const Lease& lease, int64_t plan_id,
                                                         int32_t index, uint64_t hash) {
  TM_RETURN_IF_ERROR(RequireMotion("ExecuteSegment"));
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  if (machine_.estopped()) {
    return FailedPrecondition("the rover is E_STOPPED (" + machine_.reason() +
                              "): ClearEmergencyStop first");
  }
  if (lost_.load()) return FailedPrecondition("the rover is lost: GlobalLocalize first");
  const ControlSnapshot now = loop_->Snapshot();
  ExecutionChecks checks;
  checks.map_version = map_->version();
  checks.rover_xy = now.estimate.T_map_base.translation().head<2>();
  checks.start_tolerance_m = config_.start_tolerance_m;
  auto segment = plans_.CheckExecutable(plan_id, index, hash, checks);
  if (!segment.ok()) return segment.error();
  TM_RETURN_IF_ERROR(loop_->SensorsReady());
  const int64_t id = plan_id == 0 ? plans_.current_plan_id() : plan_id;
  auto guard = BeginActivity(Activity::kDrive,
                             "segment " + std::to_string(index) + " of plan " + std::to_string(id));
  if (!guard.ok()) return guard.error();
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector3d& p : segment->waypoints) points.push_back(p.head<2>());
  auto path = guidance::Path::FromPoints(std::move(points));
  if (!path.ok()) return path.error();
  auto expiry = plans_.ApprovalExpiry(id, index);
  if (!expiry.ok()) return expiry.error();
  SegmentJob job;
  job.plan_id = id;
  job.segment_index = index;
  job.path = std::move(path).value();
  job.approval_expires = *expiry;
  job.lease_held = [this] { return leases_.Held(); };
  {
    std::lock_guard lock(mutex_);
    drive_guard_ = std::make_shared<StateMachine::Guard>(std::move(guard).value());
  }
  // The drive starts with the loop's next step, which may run before this thread goes on.
  const double start_s = Now();
  auto execution = loop_->Execute(std::move(job));
  if (!execution.ok()) {
    std::shared_ptr<StateMachine::Guard> g;
    {
      std::lock_guard lock(mutex_);
      g = std::move(drive_guard_);
    }
    return execution.error();
  }
  TM_RETURN_IF_ERROR(plans_.SetStatus(id, index, SegmentStatus::kExecuting));
  AddEventAt(start_s, "execution",
             "driving segment " + std::to_string(index) + " of plan " + std::to_string(id) + " (" +
                 Fixed(segment->length_m, 1) + " m)");
  return execution;
}

void Rover::OnExecutionDone(const Execution& e, const ExecutionResult& r) {
  const bool reached = r.outcome == ExecutionOutcome::kReached;
  (void)plans_.SetStatus(e.plan_id(), e.segment_index(),
                         reached ? SegmentStatus::kDone : SegmentStatus::kStopped,
                         std::string(ToString(r.outcome)) + ": " + r.message);
  AddEvent("execution", "segment " + std::to_string(e.segment_index()) + " of plan " +
                            std::to_string(e.plan_id()) + " ended: " +
                            std::string(ToString(r.outcome)) + ": " + r.message + " (" +
                            Fixed(r.distance_m, 2) + " m in " + Fixed(r.duration_s, 1) + " s)");
  std::shared_ptr<StateMachine::Guard> guard;
  {
    std::lock_guard lock(mutex_);
    guard = std::move(drive_guard_);
  }
  guard.reset();  // the state leaves DRIVING
  RefreshPlanPending();
}

std::shared_ptr<Execution> Rover::CancelExecution(const std::string& by, ExecutionOutcome outcome,
                                                  const std::string& why) {
  if (!loop_) return nullptr;
  auto e = loop_->current();
  if (e) e->RequestStop(outcome, why + (by.empty() ? "" : " (by " + by + ")"));
  return e;
}

// --- Lease, E-stop, status, telemetry ---------------------------------------------------------

Result<LeaseGrant> Rover::AcquireLease(const api::Principal& by, const std::string& request_id,
                                       bool break_existing) {
  if (break_existing && !api::Allows(by.role, api::Role::kSupervisor)) {
    return PermissionDenied("break_existing: breaking another's lease needs a supervisor; " +
                            by.name + " is " + std::string(api::RoleName(by.role)));
  }
  auto g = leases_.Acquire(by.name, request_id, break_existing);
  if (!g.ok()) return g;
  if (!g->broken_holder.empty()) {
    // The old holder's drive stops: nobody drives on a lease that was taken away.
    auto stopped = CancelExecution(by.name, ExecutionOutcome::kLeaseLost,
                                   "the lease was broken by a supervisor");
    AddEvent("lease", "lease of " + g->broken_holder + " broken by supervisor " + by.name);
    if (stopped) stopped->WaitDone(std::chrono::seconds(5));
  }
  if (!g->retry) {
    AddEvent("lease", "lease epoch " + std::to_string(g->lease.epoch) + " granted to " + by.name);
  }
  return g;
}

Result<LeaseGrant> Rover::RenewLease(const Lease& lease) { return leases_.Renew(lease); }

Result<bool> Rover::ReturnLease(const Lease& lease) {
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  auto stopped = CancelExecution("", ExecutionOutcome::kLeaseLost, "the lease was returned");
  TM_RETURN_IF_ERROR(leases_.Return(lease));
  AddEvent("lease", "lease epoch " + std::to_string(lease.epoch) + " returned");
  if (stopped) stopped->WaitDone(std::chrono::seconds(5));
  return stopped != nullptr;
}

EStopReport Rover::EmergencyStop(const std::string& by, const std::string& reason) {
  EStopReport report;
  report.control_period_s = loop_ ? loop_->period_s() : 0.0;
  {
    std::lock_guard lock(mutex_);
    if (machine_.estopped()) {
      report.by = estop_by_;
      report.reason = estop_reason_;
      report.t_s = estop_t_s_;
      return report;
    }
  }
  if (loop_) {
    const EStopAck ack = loop_->EmergencyStop();
    report.was_driving = ack.was_driving;
    report.applied_after_s = ack.applied_after_s;
    report.v_commanded_mps = ack.v_commanded_mps;
  }
  report.by = by.empty() ? "unnamed" : by;
  report.reason = reason;
  report.t_s = Now();
  {
    std::lock_guard lock(mutex_);
    estop_by_ = report.by;
    estop_reason_ = reason;
    estop_t_s_ = report.t_s;
    ++estop_count_;
  }
  machine_.SetEStop("by " + report.by + (reason.empty() ? "" : ": " + reason));
  AddEvent("estop", "emergency stop by " + report.by + (reason.empty() ? "" : ": " + reason) +
                        (report.was_driving ? " while driving, applied after " +
                                                  Fixed(report.applied_after_s, 4) + " s"
                                            : ""));
  return report;
}

Status Rover::ClearEmergencyStop(const Lease& lease, const api::Principal& by) {
  TM_RETURN_IF_ERROR(leases_.Check(lease));
  if (!machine_.estopped()) {
    return FailedPrecondition("the rover is not E_STOPPED (it is " +
                              std::string(ToString(machine_.state())) + ")");
  }
  std::string pressed_by;
  {
    std::lock_guard lock(mutex_);
    pressed_by = estop_by_;
  }
  if (pressed_by != by.name && pressed_by != "rover" &&
      !api::Allows(by.role, api::Role::kSupervisor)) {
    return PermissionDenied("the E-stop was pressed by " + pressed_by + ": only " + pressed_by +
                            " or a supervisor may clear it (" + by.name + " is " +
                            std::string(api::RoleName(by.role)) + ")");
  }
  if (loop_) loop_->ClearEmergencyStop();
  machine_.SetEStop(std::nullopt);
  AddEvent("estop", "emergency stop (pressed by " + pressed_by + ") cleared by " + by.name +
                        " (lease epoch " + std::to_string(lease.epoch) + ")");
  return Status::Ok();
}

localization::LocalizationHealth Rover::GetLocalizationHealth() const {
  const double odometer = loop_ ? loop_->Snapshot().odometer_m : 0.0;
  std::lock_guard lock(mutex_);
  return localization::JudgeLocalizationHealth(std::max(0.0, odometer - odometer_at_fix_),
                                               fix_sigma_position_m_, fix_sigma_yaw_rad_,
                                               fix_free_axes_, config_.health_policy);
}

int64_t Rover::estop_count() const {
  std::lock_guard lock(mutex_);
  return estop_count_;
}

RoverStatusReport Rover::GetStatus() const {
  RoverStatusReport s;
  s.state = machine_.state();
  s.state_reason = machine_.reason();
  s.t_s = Now();
  s.lease = leases_.status();
  s.pose = Pose();
  s.map_version = map_ ? map_->version() : 0;
  s.current_plan_id = plans_.current_plan_id();
  s.time_scale = time_scale();
  if (loop_) {
    const ControlSnapshot snap = loop_->Snapshot();
    s.executing_segment = snap.segment_index;
    s.drivers = loop_->Health();
    s.control_period_s = loop_->period_s();
    s.odometer_m = snap.odometer_m;
  }
  s.drivers.push_back(lidar_->Health());
  s.localization_health = GetLocalizationHealth();
  std::lock_guard lock(mutex_);
  s.estop_latched = machine_.estopped();
  s.estop_by = estop_by_;
  s.estop_reason = estop_reason_;
  s.estop_t_s = estop_t_s_;
  s.fault = fault_;
  s.scans = static_cast<int64_t>(scans_.size());
  return s;
}

Result<std::shared_ptr<TelemetryHub::Subscription>> Rover::SubscribeTelemetry(double rate_hz,
                                                                              size_t depth,
                                                                              bool lossless) {
  auto sub = hub_.Subscribe(rate_hz, depth, config_.max_telemetry_streams,
                            lossless && config_.control.lockstep, Sample());
  if (sub == nullptr) {
    return ResourceExhausted("StreamTelemetry: " + std::to_string(config_.max_telemetry_streams) +
                             " streams already run (the rover's limit); close one and retry");
  }
  return sub;
}

namespace {
// The sample's roll, pitch and yaw from its estimated pose.
TelemetrySample WithAttitude(TelemetrySample t) {
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(t.T_map_base_estimated.rotation());
  t.roll_rad = rpy.x();
  t.pitch_rad = rpy.y();
  t.yaw_rad = rpy.z();
  return t;
}
}  // namespace

TelemetrySample Rover::Sample() const {
  if (loop_) return SampleOf(loop_->Snapshot(), machine_.state());
  TelemetrySample t;
  t.wall = wall_.Now();
  t.state = machine_.state();
  t.T_map_base_estimated = T_map_base();
  t.T_map_base_true = t.T_map_base_estimated;
  return WithAttitude(std::move(t));
}

TelemetrySample Rover::SampleOf(const ControlSnapshot& s, RoverState state) const {
  TelemetrySample t;
  t.wall = wall_.Now();
  t.state = state;
  {
    t.stamp = FromUnixNanos(0) + FromSeconds(s.t_s);
    t.T_map_base_estimated = s.estimate.T_map_base;
    t.covariance = s.estimate.covariance;
    t.T_map_base_true = s.T_map_base_true;
    t.v_commanded_mps = s.v_commanded_mps;
    t.omega_commanded_radps = s.omega_commanded_radps;
    t.v_measured_mps = s.v_measured_mps;
    t.omega_measured_radps = s.omega_measured_radps;
    t.cross_track_m = s.cross_track_m;
    t.progress_m = s.progress_m;
    t.segment_length_m = s.segment_length_m;
    t.rho_m = s.rho_m;
    t.alpha_rad = s.alpha_rad;
    t.beta_rad = s.beta_rad;
    t.plan_id = s.plan_id;
    t.segment_index = s.segment_index;
    t.estop_latched = s.estop_latched;
  }
  t.localization_health = GetLocalizationHealth();
  return WithAttitude(std::move(t));
}

void Rover::SamplerLoop() {
  // Telemetry is sampled at the highest rate a client may ask for (wall clock); each
  // subscription keeps the samples due at its own rate.
  const auto period =
      std::chrono::microseconds(static_cast<int64_t>(1e6 / TelemetryHub::kMaxRateHz));
  auto next = std::chrono::steady_clock::now();
  while (sampling_.load()) {
    if (hub_.subscribers() > 0) hub_.Publish(Sample());
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now - period) next = now;
    std::this_thread::sleep_until(next);
  }
}

}  // namespace terramesh::rover
