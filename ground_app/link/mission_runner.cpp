#include "ground_app/link/mission_runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <iomanip>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "ground_app/link/lease_keeper.hpp"
#include "ground_app/link/traverse_picture.hpp"

namespace terramesh::ground {
namespace {

// How far a returned plan's start may be from the rover (the rover may begin a plan up to a metre
// away, off an impassable face under it).
constexpr double kPlanStartToleranceM = 1.5;

bool IsLinkError(const Error& e) {
  return e.code == ErrorCode::kUnavailable || e.code == ErrorCode::kDeadlineExceeded;
}

std::string Hex64(uint64_t h) {
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str();
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

double PlaneDistance(const Eigen::Vector3d& p, double x_m, double y_m) {
  return std::hypot(p.x() - x_m, p.y() - y_m);
}

// Concatenation through a stream (GCC 12's -Wrestrict misfires on some `"literal" + string`).
template <class... A>
std::string Cat(const A&... parts) {
  std::ostringstream s;
  (s << ... << parts);
  return s.str();
}

// 16 random hex digits (uids and per-run nonces).
std::string RandomHex() {
  std::random_device rd;
  const uint64_t v = (uint64_t{rd()} << 32) ^ rd() ^ static_cast<uint64_t>(ToUnixNanos(Now()));
  return Hex64(v);
}

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// "NAME:k=v,k=v" (Plan.cost_profile) -> the parameters, in order.
std::vector<db::CostParameter> ParseProfile(const std::string& profile) {
  std::vector<db::CostParameter> out;
  const size_t colon = profile.find(':');
  if (colon == std::string::npos) return out;
  std::stringstream in(profile.substr(colon + 1));
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) continue;
    try {
      out.push_back({item.substr(0, eq), std::stod(item.substr(eq + 1))});
    } catch (const std::exception&) {
      // A parameter the runner cannot read is left out of the archived profile.
    }
  }
  return out;
}

enum class Step { kNext, kDone, kFailed, kInterrupted, kNewSession };

class Runner {
 public:
  Runner(const MissionSpec& spec, const MissionRunOptions& options, const LinkFactory& connect)
      : spec_(spec), o_(options), connect_(connect) {
    if (!o_.now_s) {
      o_.now_s = [] { return static_cast<double>(ToUnixNanos(Now())) * 1e-9; };
    }
    if (!o_.sleep_s) {
      o_.sleep_s = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
    }
    address_ = !o_.server.empty()      ? o_.server
               : !spec_.server.empty() ? spec_.server
                                       : "127.0.0.1:50051";
    archive_path_ = !o_.archive.empty()      ? o_.archive
                    : !spec_.archive.empty() ? spec_.archive
                                             : "mission.db";
    picture_path_ = !o_.picture.empty() ? o_.picture : spec_.picture;
    if (picture_path_.empty()) {
      picture_path_ = std::filesystem::path(archive_path_).replace_extension(".png").string();
    }
    if (picture_path_ == "-") picture_path_.clear();
    Init();
  }

  Result<MissionResult> Run();

 private:
  void Init() { run_nonce_ = RandomHex().substr(0, 8); }
  // --- setup --------------------------------------------------------------------------------
  Status OpenArchive();
  Status StartOrResumeMission();
  Status CheckCostFunction();
  Status BeginSession(bool count_as_new);
  void EndSession();
  Status AcquireLease();
  // The two-person rule: waits (renewing the lease) until another operator approves or rejects
  // the segment on the rover; the decision and whether it approves.
  Result<std::pair<ApprovalReport, bool>> WaitForSecondOperator(int64_t plan_id,
                                                                const SegmentReport& seg);
  // Copies the rover's audit records since the last copy into the archive.
  void ArchiveAudit();

  // --- the cycle ------------------------------------------------------------------------------
  Step Cycle();
  Step Fail(const std::string& reason) {
    result_.outcome = MissionOutcome::kFailed;
    result_.reason = reason;
    Emit("failed", reason);
    return Step::kFailed;
  }
  // A step that failed: a restart starts a new session, a lost rover or anything else fails.
  Step Failed(const std::string& what, const Error& e) {
    if (restarted_) return Step::kNewSession;
    return Fail(what + ": " + e.message);
  }

  // Repeats `f` over lost links (same request id each time) until it answers or the rover is
  // gone; after a server restart returns at once with restarted_ set.
  template <class F>
  auto Call(const std::string& what, F&& f) -> decltype(f()) {
    for (;;) {
      auto r = f();
      if (r.ok() || !IsLinkError(r.error())) return r;
      ++result_.link_losses;
      Emit("link", what + ": " + r.error().message + "; reconnecting");
      Status back = Reconnect();
      if (!back.ok()) return back.error();
      if (restarted_) {
        return FailedPrecondition("the rover server restarted during " + what);
      }
    }
  }
  Status Reconnect();
  bool LooksRestarted(const RoverStatusReport& status) const;

  // --- archive helpers ----------------------------------------------------------------------
  // Request ids: the mission's uid, the rover session, the cycle within it and the step. The same
  // step of the same cycle always has the same id (a retry or a resumed run), nothing else does.
  std::string Id(const std::string& step) const {
    return Cat(uid_, ".s", session_, ".c", cycle_, ".", step);
  }
  std::string SessionPrefix() const { return Cat(uid_, ".s", session_, "."); }
  int64_t Count(const std::string& sql) {
    auto n = archive_->database().QueryInt(sql);
    return n.ok() ? *n : 0;
  }
  void ArchiveEvent(const std::string& kind, const std::string& message,
                    const std::string& request_id = "") {
    db::EventRecord e;
    e.mission_id = mission_id_;
    e.stamp = Now();
    e.kind = kind;
    e.message = message;
    e.request_id = request_id;
    if (auto r = archive_->AddEvent(e); !r.ok()) archive_error_ = r.error().message;
  }
  void DrainTelemetry();
  void FlushTelemetry();
  void Emit(const std::string& kind, const std::string& message, double fraction = -1.0);
  bool Stopped() const { return interrupted_; }
  double Elapsed() const { return o_.now_s() - mission_started_s_; }
  void RefreshTotals();
  void Finish();

  MissionSpec spec_;
  MissionRunOptions o_;
  const LinkFactory& connect_;
  std::string address_, archive_path_, picture_path_;
  std::optional<db::Archive> archive_;
  std::unique_ptr<RoverLink> link_;
  MissionResult result_;
  int64_t mission_id_ = -1;
  std::string uid_;
  std::string run_nonce_;  // fresh for every run: lease request ids are never replayed
  double mission_started_s_ = 0.0;
  std::vector<db::MissionGoal> goals_;
  int32_t session_ = 0;
  int32_t cycle_ = 0;  // within the session
  int32_t lease_attempt_ = 0;
  LeaseToken lease_;
  std::unique_ptr<LeaseKeepAlive> keep_alive_;
  std::unique_ptr<TelemetryStream> telemetry_;
  std::map<int64_t, int64_t> archive_scan_of_rover_scan_;  // this session
  int64_t known_rover_scans_ = 0;                          // this session
  Time last_rover_stamp_{};                                // this session
  Time last_telemetry_stamp_{};                            // this session
  bool restarted_ = false;
  bool interrupted_ = false;
  std::string archive_error_;
  int64_t audit_copied_ = 0;  // the last rover audit sequence in the archive (this session)
  Eigen::Vector3d position_m_ = Eigen::Vector3d::Zero();
  double yaw_rad_ = 0.0;
  double to_goal_m_ = -1.0;
  int32_t goal_index_ = 0;
  std::vector<Eigen::Vector3d> last_plan_m_;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

Result<std::pair<ApprovalReport, bool>> Runner::WaitForSecondOperator(int64_t plan_id,
                                                                      const SegmentReport& seg) {
  Emit("approval", "segment " + std::to_string(seg.index) + " of plan " + std::to_string(plan_id) +
                       " waits for a second operator (the two-person rule; hash " +
                       Hex64(seg.hash) + ")");
  const double started = o_.now_s();
  while (o_.now_s() - started < spec_.approval.wait_s) {
    if (Stopped()) return FailedPrecondition("interrupted while waiting for the second operator");
    if (keep_alive_ && keep_alive_->lost()) return FailedPrecondition("the lease was lost");
    auto current = Call("GetPlan", [&] { return link_->GetPlan(plan_id); });
    if (!current.ok()) return current.error();
    if (seg.index < 0 || static_cast<size_t>(seg.index) >= current->segments.size()) {
      return DataLoss("plan " + std::to_string(plan_id) + " lost segment " +
                      std::to_string(seg.index));
    }
    const SegmentReport& now = current->segments[static_cast<size_t>(seg.index)];
    if (now.status == "approved" || now.status == "rejected") {
      ApprovalReport a;
      a.operator_name = now.decided_by;
      a.segment_hash = now.hash;
      a.rejection_reason = now.rejection_reason;
      return std::make_pair(a, now.status == "approved");
    }
    o_.sleep_s(0.5);
  }
  return Error{ErrorCode::kDeadlineExceeded,
               "no second operator decided on segment " + std::to_string(seg.index) + " of plan " +
                   std::to_string(plan_id) + " within approval.wait_s " +
                   Fixed(spec_.approval.wait_s, 0) + " s"};
}

void Runner::ArchiveAudit() {
  if (audit_copied_ < 0) return;            // this identity may not read the audit
  for (int page = 0; page < 100; ++page) {  // at most 100,000 records a call
    auto records = link_->ListAudit(audit_copied_, 1000);
    if (!records.ok()) {
      // An identity without the role (an observer) cannot read it: said once, not fatal.
      if (records.error().code == ErrorCode::kPermissionDenied) {
        audit_copied_ = -1;
        Emit("link", "the rover's audit is not copied: " + records.error().message);
      }
      return;
    }
    if (records->records.empty()) return;
    std::vector<db::AuditRecord> rows;
    rows.reserve(records->records.size());
    for (const AuditEntry& e : records->records) {
      db::AuditRecord r;
      r.mission_id = mission_id_;
      r.origin = address_;
      r.rover_sequence = e.sequence;
      r.rover_stamp = e.stamp;
      r.unix_ns = e.unix_ns;
      r.principal = e.principal;
      r.role = e.role;
      r.auth_method = e.auth_method;
      r.peer = e.peer;
      r.method = e.method;
      r.request_id = e.request_id;
      r.request_sha256 = e.request_sha256;
      r.code = e.code;
      r.message = e.message;
      rows.push_back(std::move(r));
    }
    if (auto r = archive_->AddAudit(rows); !r.ok()) {
      archive_error_ = r.error().message;
      return;
    }
    audit_copied_ = records->records.back().sequence;
  }
}

void Runner::Emit(const std::string& kind, const std::string& message, double fraction) {
  MissionEvent e;
  e.kind = kind;
  e.message = message;
  e.cycle = result_.cycles;
  e.goal_index = goal_index_;
  e.segments_driven = result_.segments_driven;
  e.distance_driven_m = result_.distance_driven_m;
  e.to_goal_m = to_goal_m_;
  e.fraction = fraction;
  e.position_m = position_m_;
  e.yaw_rad = yaw_rad_;
  if (o_.on_event && !o_.on_event(e)) interrupted_ = true;
}

Status Runner::OpenArchive() {
  const std::filesystem::path parent = std::filesystem::path(archive_path_).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    return InvalidArgument("archive " + archive_path_ + ": folder " + parent.string() +
                           " does not exist");
  }
  auto archive = db::Archive::Open(archive_path_);
  if (!archive.ok()) return archive.error();
  archive_.emplace(std::move(*archive));
  result_.archive_path = archive_path_;
  return Status::Ok();
}

Status Runner::StartOrResumeMission() {
  auto running = archive_->FindRunningMission(spec_.hash);
  if (running.ok()) {
    mission_id_ = running->id;
    uid_ = running->uid.empty() ? Cat("mission", running->id) : running->uid;
    goals_ = running->goals;
    mission_started_s_ = static_cast<double>(ToUnixNanos(running->started_at)) * 1e-9;
    result_.resumed = true;
    session_ = static_cast<int32_t>(
        Count("SELECT COUNT(*) FROM events WHERE kind = 'session' AND mission_id = " +
              std::to_string(mission_id_)));
  } else if (running.error().code == ErrorCode::kNotFound) {
    db::MissionRecord m;
    m.name = spec_.name;
    m.mission_file = spec_.text;
    m.file_hash = spec_.hash;
    m.uid = RandomHex();
    m.server = address_;
    mission_started_s_ = o_.now_s();
    m.started_at = FromUnixNanos(static_cast<int64_t>(mission_started_s_ * 1e9));
    for (size_t i = 0; i < spec_.goals.size(); ++i) {
      m.goals.push_back({static_cast<int32_t>(i), spec_.goals[i].x_m, spec_.goals[i].y_m,
                         spec_.goals[i].tolerance_m, std::nullopt});
    }
    auto id = archive_->AddMission(m);
    if (!id.ok()) return id.error();
    mission_id_ = *id;
    uid_ = m.uid;
    goals_ = m.goals;
    session_ = 0;
  } else {
    return running.error();
  }
  result_.mission_id = mission_id_;
  result_.goals = static_cast<int32_t>(goals_.size());
  return Status::Ok();
}

Status Runner::CheckCostFunction() {
  auto functions = Call("ListCostFunctions", [&] { return link_->ListCostFunctions(); });
  if (!functions.ok()) return functions.error();
  const CostFunctionInfo* f = nullptr;
  std::string names;
  for (const auto& info : *functions) {
    names += (names.empty() ? "" : ", ") + info.name;
    if (info.name == spec_.cost_function) f = &info;
  }
  const std::string file = spec_.path;
  if (f == nullptr) {
    return InvalidArgument(file + ":" + std::to_string(spec_.cost_function_line) +
                           ": cost_function: '" + spec_.cost_function +
                           "' is not one of the rover's: " + names);
  }
  for (const auto& p : spec_.cost_parameters) {
    const CostFunctionInfo::Parameter* known = nullptr;
    std::string params;
    for (const auto& q : f->parameters) {
      params += (params.empty() ? "" : ", ") + q.name;
      if (q.name == p.name) known = &q;
    }
    const std::string where = file + ":" + std::to_string(p.line) + ": cost_parameters." + p.name;
    if (known == nullptr) {
      return InvalidArgument(where + ": not a parameter of " + f->name + " (" + params + ")");
    }
    if (p.value < known->min_value || p.value > known->max_value) {
      return InvalidArgument(where + ": " + Fixed(p.value, 3) + " is outside [" +
                             Fixed(known->min_value, 3) + ", " + Fixed(known->max_value, 3) + "] " +
                             known->unit);
    }
  }
  return Status::Ok();
}

bool Runner::LooksRestarted(const RoverStatusReport& status) const {
  return status.scans < known_rover_scans_ || status.stamp < last_rover_stamp_ ||
         (lease_.epoch > 0 && status.lease_epoch < lease_.epoch);
}

Status Runner::Reconnect() {
  const auto t0 = std::chrono::steady_clock::now();
  Error last = Unavailable("no attempt");
  for (int32_t attempt = 0; attempt <= spec_.limits.max_link_retries; ++attempt) {
    if (attempt > 0) o_.sleep_s(spec_.limits.link_retry_s);
    if (Status s = link_->WaitForConnection(spec_.limits.link_retry_s); !s.ok()) {
      last = s.error();
      continue;
    }
    auto status = link_->GetStatus();
    if (!status.ok()) {
      last = status.error();
      continue;
    }
    if (LooksRestarted(*status)) {
      restarted_ = true;
      Emit("link", "the rover server restarted (it has " + std::to_string(status->scans) +
                       " scans, this session knew " + std::to_string(known_rover_scans_) + ")");
    } else {
      Emit("link", "link to " + address_ + " restored");
    }
    result_.times.link_s += SecondsSince(t0);
    return Status::Ok();
  }
  result_.times.link_s += SecondsSince(t0);
  return Unavailable("lost the rover at " + address_ + ": no answer after " +
                     std::to_string(spec_.limits.max_link_retries + 1) + " attempts (" +
                     last.message + ")");
}

Status Runner::AcquireLease() {
  keep_alive_.reset();
  // On a resumed session the first id is the one the earlier run used: the rover hands the
  // same lease back. After that, fresh ids wait out a lease still held by a runner that died.
  for (int32_t wait = 0; wait < 60; ++wait) {
    ++lease_attempt_;
    const std::string id = Cat(SessionPrefix(), "run", run_nonce_, ".lease", lease_attempt_);
    auto lease = Call("AcquireLease", [&] { return link_->AcquireLease(id); });
    if (lease.ok()) {
      lease_ = *lease;
      const double period = std::clamp(lease_.timeout_s / 4.0, 0.05, 1.0);
      keep_alive_ = std::make_unique<LeaseKeepAlive>(link_.get(), lease_, period);
      return Status::Ok();
    }
    if (restarted_ || lease.error().code != ErrorCode::kFailedPrecondition) return lease.error();
    if (wait == 0) Emit("link", "waiting for the lease: " + lease.error().message);
    o_.sleep_s(0.5);
  }
  return FailedPrecondition("the motion lease stayed with another holder for 30 s");
}

Status Runner::BeginSession(bool count_as_new) {
  restarted_ = false;
  archive_scan_of_rover_scan_.clear();
  known_rover_scans_ = 0;
  last_rover_stamp_ = Time{};
  last_telemetry_stamp_ = Time{};
  lease_ = LeaseToken{};
  lease_attempt_ = 0;
  keep_alive_.reset();
  telemetry_.reset();
  auto status = Call("GetStatus", [&] { return link_->GetStatus(); });
  if (!status.ok()) return status.error();
  known_rover_scans_ = status->scans;
  last_rover_stamp_ = status->stamp;
  position_m_ = status->T_map_base_estimated.translation();
  yaw_rad_ = YawOf(status->T_map_base_estimated);
  if (!spec_.approval.operator_name.empty() &&
      status->caller_name != spec_.approval.operator_name) {
    return PermissionDenied("the mission runs as approval.operator '" +
                            spec_.approval.operator_name + "' but the rover at " + address_ +
                            " knows this ground station as '" + status->caller_name + "' (" +
                            status->caller_role + ", " + status->caller_auth + ")");
  }
  // A new rover session numbers its audit from 1 again (the archive ignores records it has).
  if (count_as_new && audit_copied_ > 0) audit_copied_ = 0;
  if (count_as_new) {
    ++session_;
    cycle_ = 0;
    const std::string message =
        "session " + std::to_string(session_) + " on " + address_ + " as " + status->caller_name +
        " (" + status->caller_role + ", " + status->caller_auth +
        (status->transport_secure ? ", mTLS" : ", no TLS") + "): rover state " +
        std::string(ToString(status->state)) + ", " + std::to_string(status->scans) +
        " scans, map version " + std::to_string(status->map_version);
    ArchiveEvent("session", message, Cat(uid_, ".session", session_));
    Emit("session", message);
  } else {
    // A resumed session: the cycle in progress is done again with the same request ids, which
    // the rover answers from its request log and the archive stores once.
    cycle_ = static_cast<int32_t>(
        Count(Cat("SELECT COUNT(*) FROM scans WHERE request_id LIKE '", SessionPrefix(), "c%'")));
    cycle_ = std::max(cycle_ - 1, 0);
    Emit("session", "resuming session " + std::to_string(session_) + " at cycle " +
                        std::to_string(cycle_ + 1));
  }
  result_.sessions = std::max(result_.sessions, session_);
  TM_RETURN_IF_ERROR(AcquireLease());
  // Lossless: on a lockstep rover the archive then holds the same telemetry in every run.
  auto stream = link_->StreamTelemetry(o_.telemetry_rate_hz, /*lossless=*/true);
  if (stream.ok()) telemetry_ = std::move(*stream);
  return Status::Ok();
}

void Runner::EndSession() {
  FlushTelemetry();
  DrainTelemetry();
  telemetry_.reset();
  keep_alive_.reset();
  if (!lease_.lease_id.empty() && link_ != nullptr) {
    (void)link_->ReturnLease(Cat(SessionPrefix(), "run", run_nonce_, ".return", lease_attempt_),
                             lease_);
  }
  lease_ = LeaseToken{};
  if (link_ != nullptr) ArchiveAudit();  // the session's last records, the lease's return too
}

void Runner::FlushTelemetry() {
  // On the lockstep clock the rover stands still between requests and sends one sample at the
  // time it stopped: waiting for that one makes the archived telemetry complete up to now.
  if (!telemetry_ || link_ == nullptr) return;
  auto status = link_->GetStatus();
  if (!status.ok() || !status->lockstep) return;
  const double started = o_.now_s();
  while (o_.now_s() - started < 10.0) {
    DrainTelemetry();
    if (last_telemetry_stamp_ >= status->stamp) return;
    if (!telemetry_->status().ok()) return;
    o_.sleep_s(0.01);
  }
}

void Runner::DrainTelemetry() {
  if (!telemetry_) return;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<db::TelemetrySample> batch;
  std::vector<db::EventRecord> events;
  for (const TelemetryReport& t : telemetry_->Drain()) {
    db::TelemetrySample s;
    s.rover_session = session_;
    s.stamp = t.stamp;
    s.state = std::string(ToString(t.state));
    s.T_map_base_estimated = t.T_map_base_estimated;
    s.T_map_base_true = t.T_map_base_true;
    s.speed_mps = t.v_measured_mps;
    s.yaw_rate_radps = t.omega_measured_radps;
    s.cross_track_error_m = t.cross_track_m;
    s.heading_error_rad = t.alpha_rad;
    s.position_sigma_m = t.position_sigma_m;
    batch.push_back(std::move(s));
    if (t.stamp > last_rover_stamp_) last_rover_stamp_ = t.stamp;
    if (t.stamp > last_telemetry_stamp_) last_telemetry_stamp_ = t.stamp;
    for (const auto& e : t.events) {
      events.push_back({-1, mission_id_, e.stamp, Cat("rover.", e.kind), e.message,
                        Cat(SessionPrefix(), "event", e.sequence)});
    }
  }
  if (!batch.empty()) {
    auto r = archive_->AddTelemetry(mission_id_, batch);
    if (!r.ok()) archive_error_ = r.error().message;
  }
  if (!events.empty()) {
    auto r = archive_->AddEvents(events);
    if (!r.ok()) archive_error_ = r.error().message;
  }
  result_.times.archive_s += SecondsSince(t0);
}

void Runner::RefreshTotals() {
  const std::string m = std::to_string(mission_id_);
  result_.segments_driven = static_cast<int32_t>(
      Count("SELECT COUNT(*) FROM executions e JOIN plans p ON p.id = e.plan_id WHERE "
            "p.mission_id = " +
            m + " AND e.outcome = 'reached'"));
  auto executions = archive_->ListExecutions(mission_id_);
  if (executions.ok()) {
    result_.distance_driven_m = 0.0;
    for (const auto& e : *executions) result_.distance_driven_m += e.distance_m;
  }
  result_.scans = static_cast<int32_t>(Count("SELECT COUNT(*) FROM scans WHERE mission_id = " + m));
  result_.plans = static_cast<int32_t>(Count("SELECT COUNT(*) FROM plans WHERE mission_id = " + m));
  result_.goals_reached = static_cast<int32_t>(Count(
      "SELECT COUNT(*) FROM mission_goals WHERE reached_unix_ns IS NOT NULL AND mission_id = " +
      m));
}

Step Runner::Cycle() {
  if (Stopped()) return Step::kInterrupted;
  ++cycle_;
  ++result_.cycles;
  RefreshTotals();
  if (result_.segments_driven >= spec_.limits.max_segments) {
    return Fail("segment limit " + std::to_string(spec_.limits.max_segments) +
                " (limits.max_segments) reached with goal " + std::to_string(goal_index_) + " " +
                Fixed(to_goal_m_, 1) + " m away");
  }
  if (Elapsed() > spec_.limits.max_time_s) {
    return Fail("time limit " + Fixed(spec_.limits.max_time_s, 0) +
                " s (limits.max_time_s) reached with goal " + std::to_string(goal_index_) + " " +
                Fixed(to_goal_m_, 1) + " m away");
  }
  if (keep_alive_ && keep_alive_->lost()) {
    Emit("link", "the lease was lost; acquiring it again");
    if (Status s = AcquireLease(); !s.ok()) return Failed("lease", s.error());
  }

  // --- scan -----------------------------------------------------------------------------------
  auto t = std::chrono::steady_clock::now();
  const std::string scan_id = Id("scan");
  Emit("scan", "cycle " + std::to_string(result_.cycles) + ": scanning", 0.0);
  auto acquired = Call("AcquireScan", [&] {
    return link_->AcquireScan(
        lease_, spec_.noise_seed,
        [&](const ProgressEvent& p) {
          Emit("progress", "scanning", p.fraction);
          return !Stopped();
        },
        scan_id);
  });
  if (!acquired.ok()) return Failed("scan", acquired.error());
  const int64_t rover_scan = acquired->stats.scan_id;
  known_rover_scans_ = std::max(known_rover_scans_, rover_scan);
  auto fetched = Call("GetScan", [&] { return link_->GetScan(rover_scan); });
  if (!fetched.ok()) return Failed("fetching scan " + std::to_string(rover_scan), fetched.error());
  result_.times.scan_s += SecondsSince(t);
  t = std::chrono::steady_clock::now();
  db::ScanOrigin origin;
  origin.origin = address_;
  origin.rover_scan_id = rover_scan;
  origin.mission_id = mission_id_;
  origin.request_id = scan_id;
  auto archived_scan = archive_->AddScan(fetched->scan, origin, acquired->stats.points_crc32);
  if (!archived_scan.ok()) return Fail("archiving scan: " + archived_scan.error().message);
  archive_scan_of_rover_scan_[rover_scan] = *archived_scan;
  result_.times.archive_s += SecondsSince(t);
  const std::string scan_message = "scan " + std::to_string(rover_scan) + ": " +
                                   std::to_string(acquired->stats.points) +
                                   " points, archived as scan " + std::to_string(*archived_scan);
  ArchiveEvent("scan", scan_message, scan_id + ".event");
  Emit("scan", scan_message, 1.0);
  if (Stopped()) return Step::kInterrupted;

  // --- mesh -----------------------------------------------------------------------------------
  t = std::chrono::steady_clock::now();
  const std::string mesh_id = Id("mesh");
  auto built = Call("BuildMesh", [&] {
    return link_->BuildMesh(mesh_id, lease_, rover_scan,
                            [&](const ProgressEvent& p) { Emit("progress", p.stage, p.fraction); });
  });
  if (!built.ok()) return Failed("meshing scan " + std::to_string(rover_scan), built.error());
  auto mesh = Call("GetMesh", [&] { return link_->GetMesh(rover_scan); });
  if (!mesh.ok())
    return Failed("fetching the mesh of scan " + std::to_string(rover_scan), mesh.error());
  result_.times.mesh_s += SecondsSince(t);
  t = std::chrono::steady_clock::now();
  db::MeshRecord mesh_record;
  mesh_record.mission_id = mission_id_;
  mesh_record.scan_id = *archived_scan;
  mesh_record.rover_mesh_id = rover_scan;
  mesh_record.request_id = mesh_id;
  mesh_record.created_at = Now();
  mesh_record.frame = mesh->frame == "map" ? "map" : "scanner";
  mesh_record.T_map_mesh = mesh->T_map_mesh;
  mesh_record.mesh = std::move(mesh->mesh);
  mesh_record.compute_s = built->total_s;
  if (auto r = archive_->AddMesh(mesh_record); !r.ok()) {
    return Fail("archiving the mesh: " + r.error().message);
  }
  result_.times.archive_s += SecondsSince(t);
  const std::string mesh_message = "mesh of scan " + std::to_string(rover_scan) + ": " +
                                   std::to_string(built->faces) + " faces (" +
                                   std::to_string(built->removed_cv + built->removed_perimeter) +
                                   " shadow triangles removed)";
  ArchiveEvent("mesh", mesh_message, mesh_id + ".event");
  Emit("mesh", mesh_message);
  if (Stopped()) return Step::kInterrupted;

  // --- localise -----------------------------------------------------------------------------
  if (spec_.localize) {
    t = std::chrono::steady_clock::now();
    const std::string loc_id = Id("localize");
    auto fix = Call("Localize", [&] { return link_->Localize(loc_id, lease_, rover_scan); });
    if (!fix.ok() && (restarted_ || IsLinkError(fix.error()))) {
      return Failed("localising on scan " + std::to_string(rover_scan), fix.error());
    }
    auto map = Call("GetMap", [&] { return link_->GetMap(); });
    result_.times.localize_s += SecondsSince(t);
    if (map.ok()) {
      db::MapRecord record;
      record.mission_id = mission_id_;
      record.rover_map_version = map->map_version;
      record.request_id = Id("map");
      record.created_at = Now();
      for (const auto& e : map->scans) {
        auto it = archive_scan_of_rover_scan_.find(e.scan_id);
        if (it != archive_scan_of_rover_scan_.end())
          record.scans.push_back({it->second, e.T_map_scanner});
      }
      if (auto r = archive_->AddMap(record); !r.ok()) archive_error_ = r.error().message;
    }
    std::string message = "localised on scan " + std::to_string(rover_scan) + ": ";
    if (!fix.ok()) {
      // The rover refused (the scan sees none of the map, say): it goes on on its odometry and
      // the planner on the a-priori terrain; the next scan tries again.
      message = "localisation on scan " + std::to_string(rover_scan) +
                " refused, continuing on odometry: " + fix.error().message;
    } else if (fix->anchored) {
      message += "the scan anchors the map";
    } else {
      message += std::string(fix->applied ? "correction " : "no correction applied, ") +
                 Fixed(fix->correction_m.head<2>().norm(), 2) + " m, " +
                 Fixed(RadToDeg(fix->correction_yaw_rad), 2) + " deg (" + fix->health + ")";
    }
    if (fix.ok()) {
      if (fix->has_true_pose) {
        message += "; error " + Fixed(fix->position_error_m, 2) + " m, " +
                   Fixed(RadToDeg(std::abs(fix->yaw_error_rad)), 2) + " deg";
      }
      message += "; map version " + std::to_string(fix->map_version);
    }
    ArchiveEvent("localize", message, loc_id + ".event");
    Emit("localize", message);
  }
  DrainTelemetry();
  if (Stopped()) return Step::kInterrupted;

  // --- goal reached? --------------------------------------------------------------------------
  auto status = Call("GetStatus", [&] { return link_->GetStatus(); });
  if (!status.ok()) return Failed("status", status.error());
  position_m_ = status->T_map_base_estimated.translation();
  yaw_rad_ = YawOf(status->T_map_base_estimated);
  while (goal_index_ < static_cast<int32_t>(goals_.size())) {
    db::MissionGoal& goal = goals_[static_cast<size_t>(goal_index_)];
    to_goal_m_ = PlaneDistance(position_m_, goal.x_m, goal.y_m);
    if (goal.reached_at.has_value()) {
      ++goal_index_;
      continue;
    }
    if (to_goal_m_ > goal.tolerance_m) break;
    goal.reached_at = Now();
    (void)archive_->MarkGoalReached(mission_id_, goal.index, *goal.reached_at);
    const std::string message = "goal " + std::to_string(goal.index) + " (" + Fixed(goal.x_m, 1) +
                                ", " + Fixed(goal.y_m, 1) + ") reached, " + Fixed(to_goal_m_, 2) +
                                " m from the estimate";
    ArchiveEvent("goal", message, Id("goal") + std::to_string(goal.index));
    Emit("goal", message);
    ++goal_index_;
  }
  if (goal_index_ >= static_cast<int32_t>(goals_.size())) return Step::kDone;
  const db::MissionGoal& goal = goals_[static_cast<size_t>(goal_index_)];

  // --- plan -------------------------------------------------------------------------------------
  if (result_.plans >= spec_.limits.max_replans) {
    return Fail("plan limit " + std::to_string(spec_.limits.max_replans) +
                " (limits.max_replans) reached with goal " + std::to_string(goal_index_) + " " +
                Fixed(to_goal_m_, 1) + " m away");
  }
  t = std::chrono::steady_clock::now();
  PlanRequest request;
  request.request_id = Id("plan");
  request.goal_x_m = goal.x_m;
  request.goal_y_m = goal.y_m;
  request.cost_function = spec_.cost_function;
  for (const auto& p : spec_.cost_parameters) request.parameters.emplace_back(p.name, p.value);
  request.segment_min_length_m = spec_.segment_min_length_m;
  request.segment_max_length_m = spec_.segment_max_length_m;
  request.lease = lease_;
  request.two_person_rule = spec_.approval.policy == ApprovalPolicy::kSecondOperator;
  auto plan = Call("PlanPath", [&] { return link_->PlanPath(request); });
  result_.times.plan_s += SecondsSince(t);
  if (!plan.ok()) {
    if (restarted_) return Step::kNewSession;
    return Fail("no plan to goal " + std::to_string(goal_index_) + " (" + Fixed(goal.x_m, 1) +
                ", " + Fixed(goal.y_m, 1) + "): " + plan.error().message);
  }
  if (plan->segments.empty())
    return Fail("plan " + std::to_string(plan->plan_id) + " has no segments");
  // A plan is driven only if it is the one asked for: from where the rover stands to this goal.
  if (const double off = PlaneDistance(plan->goal_m, goal.x_m, goal.y_m); off > 0.5) {
    return Fail("plan " + std::to_string(plan->plan_id) + " goes to (" +
                Fixed(plan->goal_m.x(), 2) + ", " + Fixed(plan->goal_m.y(), 2) + "), " +
                Fixed(off, 2) + " m from the goal asked for: refusing it");
  }
  // A plan this mission archived before (a resumed cycle, its id replayed) started where the rover
  // stood then; a new one must start where it stands now.
  auto archived_plan = archive_->FindByRequestId("plans", request.request_id);
  const bool replayed = archived_plan.ok() && *archived_plan >= 0;
  if (const double off = PlaneDistance(plan->start_m, position_m_.x(), position_m_.y());
      !replayed && off > kPlanStartToleranceM) {
    return Fail("plan " + std::to_string(plan->plan_id) + " starts at (" +
                Fixed(plan->start_m.x(), 2) + ", " + Fixed(plan->start_m.y(), 2) + "), " +
                Fixed(off, 2) + " m from the rover: refusing it");
  }
  t = std::chrono::steady_clock::now();
  db::PlanRecord record;
  record.mission_id = mission_id_;
  record.rover_plan_id = plan->plan_id;
  record.request_id = request.request_id;
  record.created_at = Now();
  record.cost_function = spec_.cost_function;
  record.cost_parameters = ParseProfile(plan->cost_profile);
  record.start_map = plan->start_m;
  record.goal_map = plan->goal_m;
  record.length_m = plan->length_m;
  record.cost = plan->cost;
  record.map_version = plan->map_version;
  for (const auto& s : plan->segments) {
    record.segments.push_back(
        {s.index, s.waypoints_map, s.length_m, s.max_slope_rad, s.cost, Hex64(s.hash)});
  }
  auto plan_archive_id = archive_->AddPlan(record);
  if (!plan_archive_id.ok()) return Fail("archiving the plan: " + plan_archive_id.error().message);
  result_.times.archive_s += SecondsSince(t);
  last_plan_m_ = plan->waypoints_map;
  const SegmentReport& seg = plan->segments.front();
  const std::string plan_message = "plan " + std::to_string(plan->plan_id) + " to goal " +
                                   std::to_string(goal_index_) + ": " + Fixed(plan->length_m, 1) +
                                   " m in " + std::to_string(plan->segments.size()) +
                                   " segments; next " + Fixed(seg.length_m, 1) + " m, max slope " +
                                   Fixed(RadToDeg(seg.max_slope_rad), 1) + " deg";
  ArchiveEvent("plan", plan_message, request.request_id + ".event");
  Emit("plan", plan_message);
  if (Stopped()) return Step::kInterrupted;

  // --- approve --------------------------------------------------------------------------------
  t = std::chrono::steady_clock::now();
  bool approve = false;
  std::string reason;
  const std::string policy(ToString(spec_.approval.policy));
  std::string decided_by;
  std::optional<ApprovalReport> external;  // a decision made by another operator
  switch (spec_.approval.policy) {
    case ApprovalPolicy::kAuto: {
      const double slope_deg = RadToDeg(seg.max_slope_rad);
      if (slope_deg > spec_.approval.max_slope_deg + 1e-9) {
        reason = "max slope " + Fixed(slope_deg, 1) + " deg is over approval.max_slope_deg " +
                 Fixed(spec_.approval.max_slope_deg, 1);
      } else if (seg.length_m > spec_.approval.max_length_m + 1e-6) {
        reason = "length " + Fixed(seg.length_m, 1) + " m is over approval.max_length_m " +
                 Fixed(spec_.approval.max_length_m, 1);
      } else {
        approve = true;
      }
      break;
    }
    case ApprovalPolicy::kAsk: {
      std::ostringstream prompt;
      prompt << "segment " << seg.index << " of plan " << plan->plan_id << ": "
             << Fixed(seg.length_m, 1) << " m from (" << Fixed(seg.start_pose.x(), 1) << ", "
             << Fixed(seg.start_pose.y(), 1) << ") to (" << Fixed(seg.end_pose.x(), 1) << ", "
             << Fixed(seg.end_pose.y(), 1) << "), max slope "
             << Fixed(RadToDeg(seg.max_slope_rad), 1) << " deg, hash " << Hex64(seg.hash)
             << ". Type approve, or reject REASON: ";
      Emit("approval", "waiting for the operator: " + prompt.str());
      std::string answer = o_.ask_operator ? o_.ask_operator(prompt.str()) : std::string();
      answer.erase(0, answer.find_first_not_of(" \t\r\n"));
      answer.erase(answer.find_last_not_of(" \t\r\n") + 1);
      if (answer == "approve") {
        approve = true;
      } else if (answer.rfind("reject", 0) == 0) {
        reason = answer.size() > 7 ? answer.substr(7) : "rejected by the operator";
      } else {
        reason = answer.empty() ? "no answer from the operator"
                                : "the operator typed '" + answer + "', not approve";
      }
      break;
    }
    case ApprovalPolicy::kReject:
      reason = "the mission's approval policy is reject";
      break;
    case ApprovalPolicy::kSecondOperator: {
      auto decided = WaitForSecondOperator(plan->plan_id, seg);
      if (!decided.ok()) return Failed("waiting for the second operator", decided.error());
      approve = decided->second;
      external = decided->first;
      reason = external->rejection_reason;
      break;
    }
  }
  const std::string approval_id = Id(approve ? "approve" : "reject");
  Result<ApprovalReport> decision =
      external ? Result<ApprovalReport>(*external)
      : approve
          ? Call("ApproveSegment",
                 [&] {
                   return link_->ApproveSegment(approval_id, lease_, plan->plan_id, seg.index,
                                                seg.hash, spec_.approval.valid_for_s);
                 })
          : Call("RejectSegment", [&] {
              return link_->RejectSegment(approval_id, lease_, plan->plan_id, seg.index, reason);
            });
  result_.times.approve_s += SecondsSince(t);
  if (!decision.ok()) {
    return Failed(std::string(approve ? "approving" : "rejecting") + " segment " +
                      std::to_string(seg.index) + " of plan " + std::to_string(plan->plan_id),
                  decision.error());
  }
  decided_by = decision->operator_name;
  db::ApprovalRecord approval;
  approval.plan_id = *plan_archive_id;
  approval.segment_index = seg.index;
  approval.decision = approve ? db::Decision::kApproved : db::Decision::kRejected;
  approval.operator_name = decided_by;
  approval.policy = policy;
  approval.decided_at = decision->decided_at == Time{} ? Now() : decision->decided_at;
  approval.segment_hash = Hex64(seg.hash);
  approval.reason = reason;
  approval.request_id = approval_id;
  if (auto r = archive_->AddApproval(approval); !r.ok()) {
    return Fail("archiving the approval: " + r.error().message);
  }
  const std::string approval_message = "segment " + std::to_string(seg.index) + " of plan " +
                                       std::to_string(plan->plan_id) + " " +
                                       (approve ? "approved" : "rejected") + " by " + decided_by +
                                       " (" + policy + ")" + (reason.empty() ? "" : ": " + reason);
  ArchiveEvent("approval", approval_message, approval_id + ".event");
  Emit("approval", approval_message);
  if (!approve) return Fail(approval_message);
  if (Stopped()) return Step::kInterrupted;

  // --- execute --------------------------------------------------------------------------------
  t = std::chrono::steady_clock::now();
  const std::string exec_id = Id("execute");
  db::ExecutionRecord execution;
  execution.plan_id = *plan_archive_id;
  execution.segment_index = seg.index;
  execution.request_id = exec_id;
  execution.started_at = Now();
  auto exec_row = archive_->AddExecution(execution);
  if (!exec_row.ok()) return Fail("archiving the execution: " + exec_row.error().message);
  execution.id = *exec_row;
  Emit("execute",
       "driving segment " + std::to_string(seg.index) + " of plan " +
           std::to_string(plan->plan_id) + " (" + Fixed(seg.length_m, 1) + " m)",
       0.0);
  auto last_drain = std::chrono::steady_clock::now();
  auto report = Call("ExecuteSegment", [&] {
    return link_->ExecuteSegment(
        exec_id, lease_, plan->plan_id, seg.index, seg.hash, [&](const ExecutionProgressReport& p) {
          position_m_ = p.T_map_base_estimated.translation();
          yaw_rad_ = YawOf(p.T_map_base_estimated);
          to_goal_m_ = PlaneDistance(position_m_, goal.x_m, goal.y_m);
          Emit("progress", "driving",
               p.length_m > 0.0 ? std::clamp(p.progress_m / p.length_m, 0.0, 1.0) : 0.0);
          if (SecondsSince(last_drain) > 1.0) {
            DrainTelemetry();
            last_drain = std::chrono::steady_clock::now();
          }
          return true;  // the segment is driven to its end; interruption waits for it
        });
  });
  result_.times.execute_s += SecondsSince(t);
  if (!report.ok()) {
    execution.ended_at = Now();
    execution.outcome = restarted_ ? "interrupted" : "failed";
    execution.message = report.error().message;
    (void)archive_->FinishExecution(execution);
    return Failed("driving segment " + std::to_string(seg.index) + " of plan " +
                      std::to_string(plan->plan_id),
                  report.error());
  }
  execution.ended_at = Now();
  execution.outcome = report->outcome;
  execution.distance_m = report->distance_m;
  execution.T_map_base_estimated_end = report->T_map_base_estimated;
  execution.T_map_base_true_end = report->T_map_base_true;
  execution.message = report->message;
  if (auto r = archive_->FinishExecution(execution); !r.ok()) archive_error_ = r.error().message;
  DrainTelemetry();
  position_m_ = report->T_map_base_estimated.translation();
  yaw_rad_ = YawOf(report->T_map_base_estimated);
  to_goal_m_ = PlaneDistance(position_m_, goal.x_m, goal.y_m);
  RefreshTotals();
  std::string message = "segment " + std::to_string(seg.index) + " of plan " +
                        std::to_string(plan->plan_id) + ": " + report->outcome + " after " +
                        Fixed(report->distance_m, 1) + " m";
  if (report->T_map_base_true)
    message += ", end error " + Fixed(report->end_error_true_m, 2) + " m (truth)";
  message += "; " + Fixed(to_goal_m_, 1) + " m to goal " + std::to_string(goal_index_);
  ArchiveEvent("execution", message, exec_id + ".event");
  Emit("segment", message);
  ArchiveAudit();
  if (report->reached) return Step::kNext;
  const std::string& o = report->outcome;
  if (o == "link_lost" || o == "lease_lost" || o == "approval_expired" || o == "cancelled" ||
      o == "deadline_exceeded") {
    if (o == "lease_lost") {
      if (Status s = AcquireLease(); !s.ok()) return Failed("lease", s.error());
    }
    return Step::kNext;  // stop, scan, replan from where it stands
  }
  return Fail("segment " + std::to_string(seg.index) + " of plan " + std::to_string(plan->plan_id) +
              " stopped: " + o + (report->message.empty() ? "" : " (" + report->message + ")"));
}

void Runner::Finish() {
  RefreshTotals();
  // Where the rover ended, against the simulator's truth.
  if (link_ != nullptr) {
    auto status = link_->GetStatus();
    if (status.ok()) {
      result_.final_estimated_m = status->T_map_base_estimated.translation();
      if (status->T_map_base_true) {
        result_.final_true_m = status->T_map_base_true->translation();
        result_.final_estimate_error_m =
            (result_.final_estimated_m.head<2>() - result_.final_true_m->head<2>()).norm();
      }
    }
  }
  if (!goals_.empty()) {
    const db::MissionGoal& last = goals_.back();
    result_.final_to_goal_estimated_m =
        PlaneDistance(result_.final_estimated_m, last.x_m, last.y_m);
    if (result_.final_true_m) {
      result_.final_to_goal_true_m = PlaneDistance(*result_.final_true_m, last.x_m, last.y_m);
    }
  }
  // The picture: the composite map the rover plans on, when it still answers.
  if (!picture_path_.empty()) {
    TraversePictureInput input;
    if (link_ != nullptr) {
      auto map = link_->GetMesh(0);
      if (map.ok()) {
        db::MeshRecord record;
        record.mission_id = mission_id_;
        record.request_id = Id("composite");
        record.created_at = Now();
        record.frame = "map";
        record.mesh = map->mesh;
        (void)archive_->AddMesh(record);
        input.map_mesh = std::move(map->mesh);
      }
    }
    auto path = archive_->PlannedVersusDriven(mission_id_);
    if (path.ok()) input.path = std::move(*path);
    input.last_plan_m = last_plan_m_;
    input.goals = goals_;
    std::ostringstream title;
    title << spec_.name << ": "
          << (result_.outcome == MissionOutcome::kGoalReached ? "goal reached" : "not reached")
          << ", " << result_.segments_driven << " segments, " << Fixed(result_.distance_driven_m, 1)
          << " m driven";
    if (result_.final_to_goal_true_m) {
      title << ", " << Fixed(*result_.final_to_goal_true_m, 2) << " m from the goal (truth)";
    }
    input.title = title.str();
    auto written = WriteTraversePicture(input, picture_path_);
    if (written.ok()) {
      result_.picture_path = picture_path_;
    } else {
      Emit("failed", "picture: " + written.error().message);
    }
  }
  result_.wall_s = SecondsSince(t0_);
}

Result<MissionResult> Runner::Run() {
  TM_RETURN_IF_ERROR(OpenArchive());
  TM_RETURN_IF_ERROR(StartOrResumeMission());
  Emit(result_.resumed ? "resume" : "start",
       std::string(result_.resumed ? "resuming" : "starting") + " mission " +
           std::to_string(mission_id_) + " '" + spec_.name + "' on " + address_ + ", archive " +
           archive_path_);
  ArchiveEvent(result_.resumed ? "resume" : "start",
               (result_.resumed ? "resumed on " : "started on ") + address_);

  // The first connection, with the same patience as a lost link.
  for (int32_t attempt = 0;; ++attempt) {
    auto link = connect_(address_);
    if (link.ok()) {
      link_ = std::move(*link);
      break;
    }
    if (link.error().code == ErrorCode::kInvalidArgument) return link.error();
    if (attempt >= spec_.limits.max_link_retries) {
      result_.outcome = MissionOutcome::kFailed;
      result_.reason = "the rover server is unreachable: " + link.error().message;
      Emit("failed", result_.reason);
      ArchiveEvent("failed", result_.reason);
      (void)archive_->EndMission(mission_id_, db::MissionStatus::kFailed, result_.reason, Now());
      result_.wall_s = SecondsSince(t0_);
      return result_;
    }
    o_.sleep_s(spec_.limits.link_retry_s);
  }
  if (Status s = CheckCostFunction(); !s.ok()) {
    if (s.error().code == ErrorCode::kInvalidArgument) {
      (void)archive_->EndMission(mission_id_, db::MissionStatus::kAborted, s.error().message,
                                 Now());
      return s.error();
    }
    result_.outcome = MissionOutcome::kFailed;
    result_.reason = s.error().message;
  }

  // Which session: a resumed run keeps the last one if the rover still has what it knew.
  bool new_session = true;
  if (session_ > 0 && result_.reason.empty()) {
    auto status = Call("GetStatus", [&] { return link_->GetStatus(); });
    if (status.ok()) {
      const int64_t archived =
          Count(Cat("SELECT COUNT(*) FROM scans WHERE request_id LIKE '", SessionPrefix(), "c%'"));
      const int64_t last_stamp =
          Count("SELECT COALESCE(MAX(stamp_unix_ns), 0) FROM telemetry WHERE mission_id = " +
                std::to_string(mission_id_) + " AND rover_session = " + std::to_string(session_));
      new_session = status->scans < archived || ToUnixNanos(status->stamp) < last_stamp;
    }
  }
  Step step = Step::kNext;
  if (result_.reason.empty()) {
    if (Status s = BeginSession(new_session); !s.ok()) {
      step = Fail("starting session: " + s.error().message);
    }
  } else {
    step = Step::kFailed;
  }
  // Goals reached in an earlier run.
  goal_index_ = 0;
  while (goal_index_ < static_cast<int32_t>(goals_.size()) &&
         goals_[static_cast<size_t>(goal_index_)].reached_at.has_value()) {
    ++goal_index_;
  }
  while (step == Step::kNext || step == Step::kNewSession) {
    if (step == Step::kNewSession) {
      ArchiveEvent("link", "the rover server restarted: new session");
      DrainTelemetry();  // what the old session sent before it went
      keep_alive_.reset();
      telemetry_.reset();
      if (Status s = BeginSession(true); !s.ok()) {
        step = Fail("starting session after a server restart: " + s.error().message);
        break;
      }
    }
    step = Cycle();
  }
  if (step == Step::kDone) {
    result_.outcome = MissionOutcome::kGoalReached;
    result_.reason = goals_.size() == 1 ? "goal reached"
                                        : "all " + std::to_string(goals_.size()) + " goals reached";
  } else if (step == Step::kInterrupted) {
    result_.outcome = MissionOutcome::kInterrupted;
    result_.reason = "interrupted: the mission stays running in the archive and resumes";
  }
  EndSession();
  Finish();
  if (result_.outcome != MissionOutcome::kInterrupted) {
    const auto status = result_.outcome == MissionOutcome::kGoalReached
                            ? db::MissionStatus::kGoalReached
                            : db::MissionStatus::kFailed;
    ArchiveEvent(result_.outcome == MissionOutcome::kGoalReached ? "done" : "failed",
                 result_.reason);
    (void)archive_->EndMission(mission_id_, status, result_.reason, Now());
  }
  if (!archive_error_.empty()) {
    Emit("failed", "archive: " + archive_error_);
  }
  Emit("done", result_.outcome == MissionOutcome::kGoalReached ? result_.reason
               : result_.outcome == MissionOutcome::kFailed    ? "mission failed"
                                                               : "mission interrupted");
  return result_;
}

}  // namespace

Result<MissionResult> RunMission(const MissionSpec& spec, const MissionRunOptions& options,
                                 const LinkFactory& connect) {
  Runner runner(spec, options, connect);
  return runner.Run();
}

std::string FormatSummary(const MissionResult& r) {
  std::ostringstream s;
  s << "Mission " << r.mission_id << (r.resumed ? " (resumed)" : "") << ": "
    << (r.outcome == MissionOutcome::kGoalReached ? "GOAL REACHED"
        : r.outcome == MissionOutcome::kFailed    ? "FAILED"
                                                  : "INTERRUPTED")
    << " - " << r.reason << "\n";
  s << "  goals reached      " << r.goals_reached << " of " << r.goals << "\n";
  s << "  distance driven    " << Fixed(r.distance_driven_m, 1) << " m in " << r.segments_driven
    << " segments (" << r.cycles << " cycles, " << r.plans << " plans, " << r.scans << " scans)\n";
  s << "  final position     estimate (" << Fixed(r.final_estimated_m.x(), 2) << ", "
    << Fixed(r.final_estimated_m.y(), 2) << ") m";
  if (r.final_true_m) {
    s << ", truth (" << Fixed(r.final_true_m->x(), 2) << ", " << Fixed(r.final_true_m->y(), 2)
      << ") m";
  }
  s << "\n";
  if (r.final_estimate_error_m) {
    s << "  estimate error     " << Fixed(*r.final_estimate_error_m, 3)
      << " m (rover estimate vs simulator truth)\n";
  }
  if (r.final_to_goal_estimated_m >= 0.0) {
    s << "  to the last goal   " << Fixed(r.final_to_goal_estimated_m, 2) << " m (estimate)";
    if (r.final_to_goal_true_m) s << ", " << Fixed(*r.final_to_goal_true_m, 2) << " m (truth)";
    s << "\n";
  }
  const StageTimes& t = r.times;
  s << "  time per stage     scan " << Fixed(t.scan_s, 1) << " s, mesh " << Fixed(t.mesh_s, 1)
    << " s, localise " << Fixed(t.localize_s, 1) << " s, plan " << Fixed(t.plan_s, 1)
    << " s, approve " << Fixed(t.approve_s, 1) << " s, execute " << Fixed(t.execute_s, 1)
    << " s, archive " << Fixed(t.archive_s, 1) << " s, link " << Fixed(t.link_s, 1) << " s; total "
    << Fixed(r.wall_s, 1) << " s\n";
  s << "  link               " << r.link_losses << " losses, " << r.sessions << " sessions\n";
  s << "  archive            " << r.archive_path << "\n";
  if (!r.picture_path.empty()) s << "  picture            " << r.picture_path << "\n";
  return s.str();
}

}  // namespace terramesh::ground
