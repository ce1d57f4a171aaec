#include "ground_app/console/console_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <Eigen/Geometry>

#include "common/terrain/decimation.hpp"

namespace terramesh::ground {
namespace {

using Clock = std::chrono::steady_clock;

Eigen::Vector3d RollPitchYaw(const Pose3& T) {
  const Eigen::Matrix3d R = T.rotation();
  // ZYX (yaw, pitch, roll) Euler angles.
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {roll, pitch, yaw};
}

bool IsAlarmKind(const std::string& kind) {
  for (const char* k : {"estop", "e_stop", "emergency", "fault", "alarm", "lost", "error"}) {
    if (kind.find(k) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

PreviewMesh MakePreviewMesh(const std::shared_ptr<const TriangleMesh>& full,
                            const ConsoleConfig& config) {
  const auto t0 = Clock::now();
  PreviewMesh out;
  out.mesh = full;
  if (static_cast<int64_t>(full->face_count()) <= config.preview_max_faces) return out;
  terrain::DecimationConfig dc;
  dc.target_faces = config.preview_max_faces;
  dc.max_error_m = config.preview_max_error_m;
  for (int32_t round = 0; round <= config.preview_max_doublings; ++round, dc.max_error_m *= 2.0) {
    auto coarse = std::make_shared<TriangleMesh>(*full);
    auto decimated = terrain::Decimate(*coarse, dc);
    if (!decimated.ok()) {
      out.warning = "preview decimation failed (bound " + std::to_string(dc.max_error_m) +
                    " m): " + decimated.error().ToString();
      break;
    }
    RemoveUnreferencedVertices(*coarse);
    out.mesh = std::move(coarse);
    out.error_m = dc.max_error_m;
    if (static_cast<int64_t>(out.mesh->face_count()) <= config.preview_max_faces) break;
    if (round == config.preview_max_doublings) {
      out.warning = "preview above its face budget at its largest bound";
    }
  }
  out.make_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

const char* ToString(LinkState state) {
  switch (state) {
    case LinkState::kDisconnected:
      return "disconnected";
    case LinkState::kConnecting:
      return "connecting";
    case LinkState::kConnected:
      return "connected";
    case LinkState::kLost:
      return "lost";
  }
  return "?";
}

// One thread running posted jobs in order.
class ConsoleModel::Worker {
 public:
  Worker() : thread_([this] { Run(); }) {}
  ~Worker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void Post(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_all();
  }

 private:
  void Run() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
        if (stop_) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job();
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;
};

struct ConsoleModel::State {
  mutable std::mutex mutex;
  std::condition_variable wake;  // the link thread
  bool stop = false;
  Clock::time_point start = Clock::now();
  ConsoleSnapshot snap;  // everything but the telemetry window
  std::deque<TelemetrySample> telemetry;
  double pause_t_s = 0.0;
  std::shared_ptr<RoverLink> link;
  int64_t address_generation = 0;
  LeaseToken lease;
  double lease_renewed_t_s = 0.0;
  bool estop_seen_latched = false;
  int64_t request_counter = 0;
  std::string session;
  double last_telemetry_t_s = -1.0;
  double last_status_t_s = -1.0;
  int64_t fetched_map_version = -1;  // the rover map version last fetched (GetMesh(0))
  // E-stop path.
  std::mutex estop_mutex;
  std::condition_variable estop_cv;
  std::deque<std::string> estop_reasons;
  std::thread link_thread, estop_thread;
};

ConsoleModel::ConsoleModel(ConsoleConfig config, LinkFactory factory)
    : config_(std::move(config)), factory_(std::move(factory)), state_(std::make_unique<State>()) {
  std::random_device rd;
  std::ostringstream session;
  session << "console-" << std::hex << (static_cast<uint64_t>(rd()) << 16 ^ rd());
  state_->session = session.str();
  state_->snap.telemetry_window_s = 60.0;
  commands_ = std::make_unique<Worker>();
  drive_ = std::make_unique<Worker>();
  archive_ = std::make_unique<Worker>();
  preview_ = std::make_unique<Worker>();
  state_->link_thread = std::thread([this] { LinkLoop(); });
  state_->estop_thread = std::thread([this] { EStopLoop(); });
}

ConsoleModel::~ConsoleModel() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->stop = true;
  }
  { std::lock_guard<std::mutex> lock(state_->estop_mutex); }
  state_->wake.notify_all();
  state_->estop_cv.notify_all();
  state_->link_thread.join();
  state_->estop_thread.join();
  commands_.reset();
  drive_.reset();
  archive_.reset();
  preview_.reset();  // a preview being made finishes first
}

double ConsoleModel::Seconds() const {
  return std::chrono::duration<double>(Clock::now() - state_->start).count();
}

std::shared_ptr<RoverLink> ConsoleModel::CurrentLink() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->link;
}

std::string ConsoleModel::NextRequestId(const std::string& what) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->session + "-" + what + "-" + std::to_string(++state_->request_counter);
}

// Callers hold state_->mutex.
void ConsoleModel::Log(Severity severity, const std::string& source, const std::string& text) {
  ConsoleSnapshot& s = state_->snap;
  ConsoleEvent e;
  e.id = s.events.empty() ? 1 : s.events.back().id + 1;
  e.t_s = Seconds();
  e.severity = severity;
  e.source = source;
  e.text = text;
  e.acknowledged = severity != Severity::kAlarm;
  s.events.push_back(std::move(e));
  if (severity == Severity::kAlarm) ++s.unacknowledged_alarms;
  // Drop the oldest acknowledged entries beyond the capacity; unacknowledged alarms stay.
  while (s.events.size() > config_.event_capacity) {
    auto it = std::find_if(s.events.begin(), s.events.end(),
                           [](const ConsoleEvent& x) { return x.acknowledged; });
    if (it == s.events.end()) break;
    s.events.erase(it);
  }
  ++s.serial;
}

// Callers hold state_->mutex.
void ConsoleModel::Refuse(const std::string& action, const Error& error) {
  state_->snap.refusals.push_back({Seconds(), action, error.ToString()});
  Log(Severity::kWarning, "refusal", action + ": " + error.ToString());
}

ConsoleSnapshot ConsoleModel::Snapshot() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  ConsoleSnapshot out = state_->snap;
  const double now = Seconds();
  out.t_s = now;
  out.telemetry_age_s = state_->last_telemetry_t_s < 0 ? -1.0 : now - state_->last_telemetry_t_s;
  out.status_age_s = state_->last_status_t_s < 0 ? -1.0 : now - state_->last_status_t_s;
  out.telemetry_stored = state_->telemetry.size();
  const double end = out.telemetry_paused ? state_->pause_t_s : now;
  const double begin = end - out.telemetry_window_s;
  auto first = std::lower_bound(state_->telemetry.begin(), state_->telemetry.end(), begin,
                                [](const TelemetrySample& a, double t) { return a.t_s < t; });
  for (auto it = first; it != state_->telemetry.end() && it->t_s <= end; ++it) {
    out.telemetry.push_back(*it);
  }
  return out;
}

// --- The link thread -------------------------------------------------------------------------

void ConsoleModel::Connect(const std::string& address) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.address = address;
    ++state_->address_generation;
    state_->snap.link_state = LinkState::kConnecting;
    state_->snap.link_error.clear();
    ++state_->snap.serial;
  }
  state_->wake.notify_all();
}

void ConsoleModel::Disconnect() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.address.clear();
    ++state_->address_generation;
    ++state_->snap.serial;
  }
  state_->wake.notify_all();
}

void ConsoleModel::FetchMapIfNew(RoverLink& link, int64_t version) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    // Once per rover map version; a mesh loaded from an archive stays until the next version.
    if (state_->fetched_map_version == version) return;
  }
  auto info = link.GetMap();
  auto mesh = link.GetMesh(0);
  std::shared_ptr<const TriangleMesh> shared;
  if (mesh.ok()) shared = std::make_shared<TriangleMesh>(std::move(mesh.value().mesh));
  std::lock_guard<std::mutex> lock(state_->mutex);
  MapView& map = state_->snap.map;
  ++map.fetches;
  state_->fetched_map_version = version;
  if (!mesh.ok()) {
    Log(Severity::kWarning, "map", "GetMesh(map) failed: " + mesh.error().ToString());
    return;  // not retried every poll; the next map version retries
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& v : shared->vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  map.mesh = std::move(shared);
  map.min_m = lo;
  map.max_m = hi;
  map.version = mesh.value().map_version != 0 ? mesh.value().map_version : version;
  map.origin = "rover";
  ++map.generation;
  if (info.ok()) map.scans = info.value().scans;
  Log(Severity::kInfo, "map",
      "map version " + std::to_string(map.version) + ": " + std::to_string(map.mesh->face_count()) +
          " faces, " + std::to_string(map.scans.size()) + " scans");
  StartPreview("map");
}

void ConsoleModel::StartPreview(const std::string& source) {
  MapView& map = state_->snap.map;
  map.preview_mesh.reset();
  map.preview_error_m = 0.0;
  map.preview_make_ms = 0.0;
  const int64_t generation = map.generation;
  if (static_cast<int64_t>(map.mesh->face_count()) <= config_.preview_max_faces) {
    map.preview_mesh = map.mesh;  // small enough: its own preview
    map.preview_generation = generation;
    return;
  }
  // Decimation takes ~0.6 s for 200k faces, ~5 s for 1M (docs/bench/ui.md): on its own thread,
  // so the link thread keeps polling, renewing the lease and draining telemetry meanwhile.
  preview_->Post([this, full = map.mesh, generation, source] {
    PreviewMesh preview = MakePreviewMesh(full, config_);
    std::lock_guard<std::mutex> lock(state_->mutex);
    MapView& m = state_->snap.map;
    if (m.generation != generation) return;  // a newer mesh replaced it meanwhile
    m.preview_mesh = std::move(preview.mesh);
    m.preview_error_m = preview.error_m;
    m.preview_make_ms = preview.make_ms;
    m.preview_generation = generation;
    ++state_->snap.serial;
    Log(Severity::kInfo, source,
        "preview for camera motion: " + std::to_string(m.preview_mesh->face_count()) +
            " faces within " + std::to_string(preview.error_m) + " m, " +
            std::to_string(static_cast<int64_t>(preview.make_ms)) + " ms");
    if (!preview.warning.empty()) Log(Severity::kWarning, source, preview.warning);
  });
}

void ConsoleModel::LinkLoop() {
  State& st = *state_;
  int64_t connected_generation = -1;
  double next_connect_t_s = 0.0, next_status_t_s = 0.0;
  std::unique_ptr<TelemetryStream> stream;
  bool lost_logged = false;
  for (;;) {
    std::string address;
    int64_t generation = 0;
    {
      std::unique_lock<std::mutex> lock(st.mutex);
      st.wake.wait_for(lock, std::chrono::milliseconds(40));
      if (st.stop) break;
      address = st.snap.address;
      generation = st.address_generation;
      if (generation != connected_generation && st.link) {
        st.link.reset();  // a new address (or none): drop the old link
        stream.reset();
        st.snap.link_state = address.empty() ? LinkState::kDisconnected : LinkState::kConnecting;
        st.snap.lease_held = false;
        ++st.snap.serial;
        if (address.empty()) Log(Severity::kInfo, "link", "disconnected");
      }
    }
    if (address.empty()) {
      connected_generation = generation;
      continue;
    }
    std::shared_ptr<RoverLink> link = CurrentLink();
    const double now = Seconds();
    if (!link) {
      if (now < next_connect_t_s && generation == connected_generation) continue;
      connected_generation = generation;
      auto made = factory_(address);
      std::lock_guard<std::mutex> lock(st.mutex);
      if (st.address_generation != generation) continue;
      if (!made.ok()) {
        st.snap.link_state = LinkState::kLost;
        st.snap.link_error = made.error().ToString();
        if (!lost_logged)
          Log(Severity::kWarning, "link",
              "cannot connect to " + address + ": " + made.error().ToString());
        lost_logged = true;
        next_connect_t_s = now + config_.reconnect_period_s;
        ++st.snap.serial;
        continue;
      }
      st.link = std::shared_ptr<RoverLink>(std::move(made.value()));
      link = st.link;
      Log(Severity::kInfo, "link", "connected to " + address);
      lost_logged = false;
      next_status_t_s = 0.0;
      commands_->Post([this, link] {
        auto functions = link->ListCostFunctions();
        std::lock_guard<std::mutex> lock2(state_->mutex);
        if (!functions.ok()) {
          Refuse("list cost functions", functions.error());
          return;
        }
        state_->snap.cost_functions = functions.value();
        ++state_->snap.serial;
        if (state_->snap.cost_function.empty() && !functions.value().empty()) {
          const auto& list = functions.value();
          auto it = std::find_if(list.begin(), list.end(), [](const CostFunctionInfo& f) {
            return f.name == "distance_slope";
          });
          const CostFunctionInfo& f = it != list.end() ? *it : list.front();
          state_->snap.cost_function = f.name;
          state_->snap.parameters.clear();
          for (const auto& p : f.parameters) {
            state_->snap.parameters.emplace_back(p.name, p.default_value);
          }
        }
      });
    }

    if (now >= next_status_t_s) {
      next_status_t_s = now + config_.status_period_s;
      const auto t0 = Clock::now();
      auto status = link->GetStatus();
      const double rtt_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      int64_t map_version = -1;
      {
        std::lock_guard<std::mutex> lock(st.mutex);
        if (st.address_generation != generation) continue;
        if (!status.ok()) {
          if (st.snap.link_state != LinkState::kLost) {
            Log(Severity::kAlarm, "link", "link lost: " + status.error().ToString());
          }
          st.snap.link_state = LinkState::kLost;
          st.snap.link_error = status.error().ToString();
          ++st.snap.serial;
        } else {
          if (st.snap.link_state == LinkState::kLost) Log(Severity::kInfo, "link", "link back");
          st.snap.link_state = LinkState::kConnected;
          st.snap.link_error.clear();
          st.snap.rtt_ms = rtt_ms;
          st.last_status_t_s = Seconds();
          const RoverStatusReport& r = status.value();
          st.snap.identity = r.caller_name;
          st.snap.identity_role = r.caller_role;
          st.snap.transport_secure = r.transport_secure;
          if (r.estop_latched && !st.estop_seen_latched) {
            Log(Severity::kAlarm, "e-stop",
                "E-stop latched by " + r.estop_by + ": " + r.estop_reason);
          }
          st.estop_seen_latched = r.estop_latched;
          if (!r.fault.empty() && (!st.snap.status || st.snap.status->fault != r.fault)) {
            Log(Severity::kAlarm, "rover", "fault: " + r.fault);
          }
          if (st.snap.lease_held && (!r.lease_held || r.lease_epoch != st.lease.epoch)) {
            st.snap.lease_held = false;
            Log(Severity::kAlarm, "lease",
                "the lease was lost (now epoch " + std::to_string(r.lease_epoch) + ", holder '" +
                    r.lease_holder + "')");
          }
          st.snap.status = r;
          map_version = r.map_version;
          ++st.snap.serial;
        }
      }
      if (map_version >= 0) FetchMapIfNew(*link, map_version);
    }

    // Lease keep-alive: renew at a third of the timeout.
    LeaseToken lease;
    bool renew = false;
    {
      std::lock_guard<std::mutex> lock(st.mutex);
      renew = st.snap.lease_held && Seconds() - st.lease_renewed_t_s > st.lease.timeout_s / 3.0;
      lease = st.lease;
    }
    if (renew) {
      auto renewed = link->RenewLease(lease);
      std::lock_guard<std::mutex> lock(st.mutex);
      if (renewed.ok()) {
        st.lease = renewed.value();
        st.lease_renewed_t_s = Seconds();
        ++st.snap.lease_renewals;
      } else if (renewed.error().code != ErrorCode::kUnavailable && st.snap.lease_held) {
        st.snap.lease_held = false;
        Log(Severity::kAlarm, "lease", "renewal refused: " + renewed.error().ToString());
      }
      ++st.snap.serial;
    }

    // Telemetry.
    if (!stream || !stream->status().ok()) {
      stream.reset();
      auto opened = link->StreamTelemetry(config_.telemetry_rate_hz);
      if (opened.ok()) stream = std::move(opened.value());
    }
    if (stream) {
      std::vector<TelemetryReport> samples = stream->Drain();
      if (!samples.empty()) {
        std::lock_guard<std::mutex> lock(st.mutex);
        const double t = Seconds();
        st.last_telemetry_t_s = t;
        for (const TelemetryReport& r : samples) {
          TelemetrySample s;
          s.t_s = t;
          s.rover_t_s = 1e-9 * static_cast<double>(ToUnixNanos(r.stamp));
          s.sequence = r.sequence;
          s.state = r.state;
          s.position_m = r.T_map_base_estimated.translation();
          s.rpy_rad = RollPitchYaw(r.T_map_base_estimated);
          if (r.T_map_base_true) {
            s.has_truth = true;
            s.true_position_m = r.T_map_base_true->translation();
            s.true_yaw_rad = RollPitchYaw(*r.T_map_base_true).z();
          }
          s.v_mps = r.v_measured_mps;
          s.omega_radps = r.omega_measured_radps;
          s.cross_track_m = r.cross_track_m;
          s.alpha_rad = r.alpha_rad;
          s.sigma_m = r.position_sigma_m;
          auto& path = st.snap.driven_path_m;
          if (path.empty() || (path.back() - s.position_m).norm() > 0.1) {
            path.push_back(s.position_m);
          }
          st.telemetry.push_back(s);
          while (st.telemetry.size() > config_.telemetry_capacity) st.telemetry.pop_front();
          for (const RoverEventReport& e : r.events) {
            Log(IsAlarmKind(e.kind) ? Severity::kAlarm : Severity::kInfo, "rover",
                e.kind + ": " + e.message);
          }
          ++st.snap.telemetry_received;
        }
        ++st.snap.serial;
      }
    }
  }
}

// --- E-stop ------------------------------------------------------------------------------------

void ConsoleModel::EmergencyStop(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    ++state_->snap.estops_pressed;
    Log(Severity::kAlarm, "e-stop", "E-STOP pressed: " + reason);
  }
  {
    std::lock_guard<std::mutex> lock(state_->estop_mutex);
    state_->estop_reasons.push_back(reason);
  }
  state_->estop_cv.notify_all();
}

void ConsoleModel::EStopLoop() {
  State& st = *state_;
  for (;;) {
    std::string reason;
    {
      std::unique_lock<std::mutex> lock(st.estop_mutex);
      st.estop_cv.wait(lock, [&] {
        std::lock_guard<std::mutex> inner(st.mutex);
        return st.stop || !st.estop_reasons.empty();
      });
      if (st.estop_reasons.empty()) return;  // stopping
      reason = st.estop_reasons.front();
      st.estop_reasons.pop_front();
    }
    // Retried while the link is down (up to ~30 s): a stop must not be lost.
    for (int attempt = 0; attempt < 150; ++attempt) {
      std::shared_ptr<RoverLink> link = CurrentLink();
      Status sent = Unavailable("no link to a rover");
      if (link) {
        {
          std::lock_guard<std::mutex> lock(st.mutex);
          ++st.snap.estops_sent;
        }
        sent = link->EmergencyStop(NextRequestId("estop"), reason);
      }
      {
        std::lock_guard<std::mutex> lock(st.mutex);
        if (sent.ok()) {
          ++st.snap.estops_confirmed;
          st.snap.estop_result = "E-stop applied by the rover";
          Log(Severity::kAlarm, "e-stop", "E-stop confirmed by the rover");
          break;
        }
        st.snap.estop_result = "E-stop NOT confirmed: " + sent.error().ToString();
        if (attempt == 0) Refuse("e-stop", sent.error());
        ++st.snap.serial;
        if (st.stop) return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
}

// --- Commands ----------------------------------------------------------------------------------

void ConsoleModel::TakeLease() {
  commands_->Post([this] {
    auto link = CurrentLink();
    const std::string id = NextRequestId("lease");
    if (!link) {
      std::lock_guard<std::mutex> lock(state_->mutex);
      Refuse("take lease", Unavailable("not connected"));
      return;
    }
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      state_->snap.busy = "taking the lease";
    }
    auto lease = link->AcquireLease(id);
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.busy.clear();
    if (!lease.ok()) {
      Refuse("take lease", lease.error());
      return;
    }
    state_->lease = lease.value();
    state_->lease_renewed_t_s = Seconds();
    state_->snap.lease_held = true;
    state_->snap.lease_epoch = lease.value().epoch;
    state_->snap.lease_timeout_s = lease.value().timeout_s;
    Log(Severity::kInfo, "lease",
        "lease taken (epoch " + std::to_string(lease.value().epoch) + ")");
  });
}

void ConsoleModel::PostLeaseCall(
    const std::string& action, const std::string& id_prefix,
    std::function<Status(RoverLink&, const std::string&, const LeaseToken&)> call,
    std::function<void()> done) {
  commands_->Post([this, action, id_prefix, call = std::move(call), done = std::move(done)] {
    auto link = CurrentLink();
    LeaseToken lease;
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      lease = state_->lease;
    }
    const std::string id = NextRequestId(id_prefix);
    Status status = link ? call(*link, id, lease) : Status(Unavailable("not connected"));
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (!status.ok()) {
      Refuse(action, status.error());
      return;
    }
    done();
  });
}

void ConsoleModel::ReturnLease() {
  PostLeaseCall(
      "return lease", "return",
      [](RoverLink& link, const std::string& id, const LeaseToken& lease) {
        return link.ReturnLease(id, lease);
      },
      [this] {
        state_->snap.lease_held = false;
        Log(Severity::kInfo, "lease", "lease returned");
      });
}

void ConsoleModel::ClearEmergencyStop() {
  PostLeaseCall(
      "clear E-stop", "clear-estop",
      [](RoverLink& link, const std::string& id, const LeaseToken& lease) {
        return link.ClearEmergencyStop(id, lease);
      },
      [this] {
        state_->snap.estop_result = "E-stop cleared by " + state_->snap.identity;
        ++state_->snap.serial;
        Log(Severity::kInfo, "e-stop", "E-stop cleared by " + state_->snap.identity);
      });
}

void ConsoleModel::SelectCostFunction(const std::string& name) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  for (const auto& f : state_->snap.cost_functions) {
    if (f.name != name) continue;
    state_->snap.cost_function = name;
    state_->snap.parameters.clear();
    for (const auto& p : f.parameters)
      state_->snap.parameters.emplace_back(p.name, p.default_value);
    ++state_->snap.serial;
    return;
  }
  Refuse("select cost function", NotFound("the server lists no cost function '" + name + "'"));
}

void ConsoleModel::SetParameter(const std::string& name, double value) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  for (auto& [key, v] : state_->snap.parameters) {
    if (key == name) {
      v = value;
      ++state_->snap.serial;
      return;
    }
  }
  Refuse("set parameter", NotFound("cost function '" + state_->snap.cost_function +
                                   "' has no parameter '" + name + "'"));
}

std::optional<RayHit> ConsoleModel::Pick(const Ray& ray) {
  std::shared_ptr<const TriangleMesh> mesh;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    mesh = state_->snap.map.mesh;
  }
  if (!mesh) return std::nullopt;
  auto hit = PickMesh(*mesh, ray);
  if (hit) {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.previous_pick = state_->snap.pick;
    state_->snap.pick = hit;
    ++state_->snap.serial;
  }
  return hit;
}

void ConsoleModel::SetGoal(const Eigen::Vector2d& goal_m) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->snap.goal_m = goal_m;
  ++state_->snap.serial;
}

void ConsoleModel::RequestPlan() {
  PlanRequest request;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (!state_->snap.goal_m) {
      Refuse("plan", FailedPrecondition("no goal: pick a point on the map and set it as goal"));
      return;
    }
    request.goal_x_m = state_->snap.goal_m->x();
    request.goal_y_m = state_->snap.goal_m->y();
    request.cost_function = state_->snap.cost_function;
    request.parameters = state_->snap.parameters;
    request.segment_min_length_m = config_.segment_min_length_m;
    request.segment_max_length_m = config_.segment_max_length_m;
  }
  request.request_id = NextRequestId("plan");
  commands_->Post([this, request]() mutable {
    auto link = CurrentLink();
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      if (!link) {
        Refuse("plan", Unavailable("not connected"));
        return;
      }
      request.lease = state_->lease;  // as the commands before this one left it
      state_->snap.busy = "planning";
      ++state_->snap.serial;
    }
    auto plan = link->PlanPath(request);
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.busy.clear();
    if (!plan.ok()) {
      Refuse("plan", plan.error());
      return;
    }
    const PlanReport& p = plan.value();
    PlanView view;
    view.plan_id = p.plan_id;
    view.map_version = p.map_version;
    view.cost_profile = p.cost_profile;
    view.start_m = p.start_m;
    view.goal_m = p.goal_m;
    view.length_m = p.length_m;
    view.cost = p.cost;
    view.max_slope_rad = p.max_slope_rad;
    view.compute_s = p.compute_s;
    view.nodes_expanded = p.nodes_expanded;
    for (const SegmentReport& s : p.segments) {
      SegmentRow row;
      row.index = s.index;
      row.length_m = s.length_m;
      row.cost = s.cost;
      row.max_slope_rad = s.max_slope_rad;
      row.est_time_s = s.length_m / config_.nominal_speed_mps;
      row.hash = s.hash;
      row.waypoints_map = s.waypoints_map;
      view.segments.push_back(std::move(row));
    }
    std::ostringstream msg;
    msg << "plan " << p.plan_id << ": " << p.segments.size() << " segments, " << p.length_m
        << " m, cost " << p.cost;
    auto& previous = state_->snap.previous_plans;
    if (state_->snap.plan) previous.insert(previous.begin(), std::move(*state_->snap.plan));
    if (previous.size() > ConsoleSnapshot::kComparedPlans) {
      previous.resize(ConsoleSnapshot::kComparedPlans);
    }
    state_->snap.plan = std::move(view);
    Log(Severity::kInfo, "plan", msg.str());
  });
}

namespace {
SegmentRow* FindRow(ConsoleSnapshot& s, int64_t plan_id, int32_t index) {
  if (!s.plan || s.plan->plan_id != plan_id) return nullptr;
  for (auto& row : s.plan->segments) {
    if (row.index == index) return &row;
  }
  return nullptr;
}
}  // namespace

std::optional<ConsoleModel::SegmentTarget> ConsoleModel::TargetSegmentLocked(
    const std::string& action, const RoverLink* link, int32_t segment_index) {
  SegmentRow* row = state_->snap.plan
                        ? FindRow(state_->snap, state_->snap.plan->plan_id, segment_index)
                        : nullptr;
  if (!link || !row) {
    Refuse(action, !link ? Unavailable("not connected") : NotFound("no such segment"));
    return std::nullopt;
  }
  return SegmentTarget{state_->lease, state_->snap.plan->plan_id, row->hash};
}

void ConsoleModel::Approve(int32_t segment_index) {
  commands_->Post([this, segment_index] {
    auto link = CurrentLink();
    const std::string action = "approve segment " + std::to_string(segment_index);
    std::optional<SegmentTarget> target;
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      target = TargetSegmentLocked(action, link.get(), segment_index);
    }
    if (!target) return;
    const int64_t plan_id = target->plan_id;
    auto approval = link->ApproveSegment(NextRequestId("approve"), target->lease, plan_id,
                                         segment_index, target->hash, config_.approval_valid_for_s);
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (!approval.ok()) {
      Refuse(action, approval.error());
      return;
    }
    if (SegmentRow* row = FindRow(state_->snap, plan_id, segment_index)) {
      row->state = "approved";
      row->decided_by = approval.value().operator_name;
      row->expires_at = approval.value().expires_at;
    }
    Log(Severity::kInfo, "plan", action + " by " + approval.value().operator_name);
  });
}

void ConsoleModel::Reject(int32_t segment_index, const std::string& reason) {
  commands_->Post([this, segment_index, reason] {
    auto link = CurrentLink();
    const std::string action = "reject segment " + std::to_string(segment_index);
    LeaseToken lease;
    int64_t plan_id = 0;
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      if (!link || !state_->snap.plan) {
        Refuse(action, !link ? Unavailable("not connected") : NotFound("no plan"));
        return;
      }
      lease = state_->lease;
      plan_id = state_->snap.plan->plan_id;
    }
    auto rejection =
        link->RejectSegment(NextRequestId("reject"), lease, plan_id, segment_index, reason);
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (!rejection.ok()) {
      Refuse(action, rejection.error());
      return;
    }
    if (SegmentRow* row = FindRow(state_->snap, plan_id, segment_index)) {
      row->state = "rejected";
      row->decided_by = rejection.value().operator_name;
      row->rejection_reason = reason;
    }
    Log(Severity::kInfo, "plan", action + ": " + reason);
  });
}

void ConsoleModel::Execute(int32_t segment_index) {
  // Through the command queue first, so an approval clicked just before is sent before it.
  commands_->Post(
      [this, segment_index] { drive_->Post([this, segment_index] { Drive(segment_index); }); });
}

void ConsoleModel::Drive(int32_t segment_index) {
  {
    auto link = CurrentLink();
    const std::string action = "execute segment " + std::to_string(segment_index);
    LeaseToken lease;
    int64_t plan_id = 0;
    uint64_t hash = 0;
    std::string previous_state;
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      const std::optional<SegmentTarget> target =
          TargetSegmentLocked(action, link.get(), segment_index);
      if (!target) return;
      lease = target->lease;
      plan_id = target->plan_id;
      hash = target->hash;
      SegmentRow* row = FindRow(state_->snap, plan_id, segment_index);
      previous_state = row->state;
      row->state = "executing";
      row->progress_m = 0.0;
      state_->snap.driving = true;
      Log(Severity::kInfo, "drive", action);
    }
    auto report = link->ExecuteSegment(
        NextRequestId("execute"), lease, plan_id, segment_index, hash,
        [&](const ExecutionProgressReport& p) {
          std::lock_guard<std::mutex> lock(state_->mutex);
          if (SegmentRow* row = FindRow(state_->snap, plan_id, segment_index)) {
            row->progress_m = p.progress_m;
          }
          ++state_->snap.serial;
          return true;
        });
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.driving = false;
    SegmentRow* row = FindRow(state_->snap, plan_id, segment_index);
    if (!report.ok()) {
      if (row) row->state = previous_state;
      Refuse(action, report.error());
      return;
    }
    if (row) {
      row->state = report.value().reached ? "done" : "stopped";
      row->outcome = report.value().outcome;
      row->progress_m = report.value().distance_m;
    }
    std::ostringstream msg;
    msg << action << ": " << report.value().outcome << " after " << report.value().distance_m
        << " m";
    if (!report.value().message.empty()) msg << " (" << report.value().message << ")";
    Log(report.value().reached ? Severity::kInfo : Severity::kAlarm, "drive", msg.str());
  }
}

void ConsoleModel::AcknowledgeAlarms() {
  std::lock_guard<std::mutex> lock(state_->mutex);
  for (auto& e : state_->snap.events) e.acknowledged = true;
  state_->snap.unacknowledged_alarms = 0;
  ++state_->snap.serial;
}

void ConsoleModel::SetTelemetryPaused(bool paused) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  if (paused && !state_->snap.telemetry_paused) state_->pause_t_s = Seconds();
  state_->snap.telemetry_paused = paused;
  ++state_->snap.serial;
}

void ConsoleModel::SetTelemetryWindow(double window_s) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->snap.telemetry_window_s = std::clamp(window_s, 1.0, 3600.0);
  ++state_->snap.serial;
}

// --- The archive -------------------------------------------------------------------------------

void ConsoleModel::OpenArchive(const std::string& path) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->snap.archive = ArchiveBrowser{};
    state_->snap.archive.path = path;
    state_->snap.archive.loading = true;
    ++state_->snap.serial;
  }
  archive_->Post([this, path] {
    auto listing = ListArchive(path);
    std::lock_guard<std::mutex> lock(state_->mutex);
    ArchiveBrowser& a = state_->snap.archive;
    if (a.path != path) return;
    a.loading = false;
    if (!listing.ok()) {
      a.error = listing.error().ToString();
      Log(Severity::kWarning, "archive", "cannot open " + path + ": " + a.error);
      return;
    }
    a.listing = std::move(listing.value());
    Log(Severity::kInfo, "archive",
        "opened " + path + ": " + std::to_string(a.listing->missions.size()) + " missions, " +
            std::to_string(a.listing->scans.size()) + " scans");
  });
}

void ConsoleModel::SelectArchiveMission(int64_t mission_id) {
  std::string path;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    path = state_->snap.archive.path;
    state_->snap.archive.loading = true;
    state_->snap.archive.mission_id = mission_id;
  }
  archive_->Post([this, path, mission_id] {
    auto archive = OpenArchiveForReading(path);
    ArchiveBrowser loaded;
    std::string error;
    if (!archive.ok()) {
      error = archive.error().ToString();
    } else {
      auto meshes = archive.value().ListMeshes(mission_id);
      auto plans = archive.value().ListPlans(mission_id);
      auto path_ = archive.value().PlannedVersusDriven(mission_id);
      if (meshes.ok()) loaded.meshes = std::move(meshes.value());
      if (plans.ok()) {
        loaded.plans = std::move(plans.value());
        for (const auto& p : loaded.plans) {
          auto approvals = archive.value().ListApprovals(p.id);
          if (approvals.ok()) {
            for (auto& a : approvals.value()) loaded.approvals.push_back(std::move(a));
          }
        }
      } else {
        error = plans.error().ToString();
      }
      if (path_.ok()) {
        loaded.replay_path = path_.value().driven_estimated;
        loaded.replay_truth = path_.value().driven_true;
      }
    }
    std::lock_guard<std::mutex> lock(state_->mutex);
    ArchiveBrowser& a = state_->snap.archive;
    if (a.path != path) return;
    a.loading = false;
    a.error = error;
    for (auto& m : loaded.meshes) m.record.mesh = TriangleMesh{};  // listed, not loaded
    a.meshes = std::move(loaded.meshes);
    a.plans = std::move(loaded.plans);
    a.approvals = std::move(loaded.approvals);
    a.replay_path = std::move(loaded.replay_path);
    a.replay_truth = std::move(loaded.replay_truth);
    ++state_->snap.serial;
  });
}

void ConsoleModel::LoadArchiveMesh(int64_t mesh_id) {
  std::string path;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    path = state_->snap.archive.path;
  }
  archive_->Post([this, path, mesh_id] {
    auto archive = OpenArchiveForReading(path);
    Result<db::MeshRecord> record =
        archive.ok() ? archive.value().LoadMesh(mesh_id) : Result<db::MeshRecord>(archive.error());
    std::shared_ptr<TriangleMesh> mesh;
    if (record.ok()) {
      mesh = std::make_shared<TriangleMesh>(std::move(record.value().mesh));
      for (auto& v : mesh->vertices) v = record.value().T_map_mesh * v;
    }
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (!record.ok()) {
      Log(Severity::kWarning, "archive",
          "cannot load mesh " + std::to_string(mesh_id) + ": " + record.error().ToString());
      return;
    }
    MapView& map = state_->snap.map;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& v : mesh->vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    map.mesh = std::move(mesh);
    map.min_m = lo;
    map.max_m = hi;
    map.origin = "archive mesh " + std::to_string(mesh_id);
    map.version = 0;  // the rover's next map version replaces it (FetchMapIfNew)
    ++map.generation;
    Log(Severity::kInfo, "archive", "loaded " + map.origin + " into the view");
    StartPreview("archive");
  });
}

}  // namespace terramesh::ground
