#include "rover_server/core/plan_book.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace terramesh::rover {
namespace {

class Fnv1a64 {
 public:
  void Bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      hash_ ^= p[i];
      hash_ *= 0x100000001b3ull;
    }
  }
  // Little-endian bytes of an integer or an IEEE-754 double (the machines we run on are LE; the
  // layout is fixed by writing byte by byte).
  void U64(uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    Bytes(b, 8);
  }
  void F64(double v) {
    uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    U64(bits);
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ull;
};

std::string Hex(uint64_t v) {
  char buffer[24];
  std::snprintf(buffer, sizeof buffer, "0x%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

std::string Name(int64_t plan_id, int32_t index) {
  return "segment " + std::to_string(index) + " of plan " + std::to_string(plan_id);
}

std::string Fixed(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

}  // namespace

std::string_view ToString(SegmentStatus status) {
  switch (status) {
    case SegmentStatus::kPlanned:
      return "PLANNED";
    case SegmentStatus::kApproved:
      return "APPROVED";
    case SegmentStatus::kRejected:
      return "REJECTED";
    case SegmentStatus::kExecuting:
      return "EXECUTING";
    case SegmentStatus::kDone:
      return "DONE";
    case SegmentStatus::kStopped:
      return "STOPPED";
  }
  return "?";
}

uint64_t SegmentHash(int64_t map_version, const std::string& cost_profile,
                     const std::vector<Eigen::Vector3d>& waypoints, const guidance::Pose2& start) {
  Fnv1a64 h;
  h.U64(static_cast<uint64_t>(map_version));
  h.U64(cost_profile.size());
  h.Bytes(cost_profile.data(), cost_profile.size());
  h.U64(waypoints.size());
  for (const Eigen::Vector3d& p : waypoints) {
    h.F64(p.x());
    h.F64(p.y());
    h.F64(p.z());
  }
  h.F64(start.x_m);
  h.F64(start.y_m);
  h.F64(start.yaw_rad);
  return h.value();
}

KeptPlan PlanBook::Add(KeptPlan plan) {
  std::lock_guard lock(mutex_);
  plan.plan_id = next_id_++;
  for (PlannedSegment& s : plan.segments) {
    s.hash = SegmentHash(plan.map_version, plan.cost_profile, s.waypoints, s.start);
    s.status = SegmentStatus::kPlanned;
    s.approval.reset();
  }
  current_ = plan.plan_id;
  plans_[plan.plan_id] = plan;
  while (plans_.size() > max_plans_) plans_.erase(plans_.begin());
  return plan;
}

Result<KeptPlan> PlanBook::Get(int64_t plan_id) const {
  std::lock_guard lock(mutex_);
  const int64_t id = plan_id == 0 ? current_ : plan_id;
  auto it = plans_.find(id);
  if (it == plans_.end()) {
    if (plan_id == 0) return NotFound("plan_id: 0 asks for the current plan, and there is none");
    return NotFound("plan_id: no plan " + std::to_string(plan_id) + " on this rover (" +
                    std::to_string(plans_.size()) + " kept)");
  }
  return it->second;
}

int64_t PlanBook::current_plan_id() const {
  std::lock_guard lock(mutex_);
  return current_;
}

bool PlanBook::CurrentPlanPending() const {
  std::lock_guard lock(mutex_);
  auto it = plans_.find(current_);
  if (it == plans_.end()) return false;
  for (const PlannedSegment& s : it->second.segments) {
    if (s.status == SegmentStatus::kPlanned || s.status == SegmentStatus::kApproved) return true;
  }
  return false;
}

Result<PlannedSegment*> PlanBook::FindLocked(int64_t plan_id, int32_t index) {
  auto it = plans_.find(plan_id == 0 ? current_ : plan_id);
  if (it == plans_.end()) {
    return NotFound("plan_id: no plan " + std::to_string(plan_id) + " on this rover");
  }
  auto& segments = it->second.segments;
  if (index < 0 || static_cast<size_t>(index) >= segments.size()) {
    return NotFound("segment_index: " + std::to_string(index) + " is not a segment of plan " +
                    std::to_string(it->first) + " (it has " + std::to_string(segments.size()) +
                    ")");
  }
  return &segments[static_cast<size_t>(index)];
}

Result<const PlannedSegment*> PlanBook::FindLocked(int64_t plan_id, int32_t index) const {
  auto found = const_cast<PlanBook*>(this)->FindLocked(plan_id, index);
  if (!found.ok()) return found.error();
  return static_cast<const PlannedSegment*>(*found);
}

Result<ApprovalRecord> PlanBook::Approve(int64_t plan_id, int32_t index, uint64_t hash,
                                         const std::string& operator_name, double valid_for_s) {
  if (operator_name.empty()) return InvalidArgument("operator_name: empty (who approves?)");
  if (!std::isfinite(valid_for_s) || valid_for_s <= 0.0 || valid_for_s > 86400.0) {
    return InvalidArgument("valid_for_s: " + std::to_string(valid_for_s) +
                           " (expected 0 < valid_for_s <= 86400)");
  }
  std::lock_guard lock(mutex_);
  auto found = FindLocked(plan_id, index);
  if (!found.ok()) return found.error();
  PlannedSegment& s = **found;
  if (hash != s.hash) {
    return FailedPrecondition(Name(plan_id, index) + " is altered: segment_hash " + Hex(hash) +
                              " is not the segment's " + Hex(s.hash));
  }
  if (s.status != SegmentStatus::kPlanned && s.status != SegmentStatus::kApproved) {
    return FailedPrecondition(Name(plan_id, index) + " is " + std::string(ToString(s.status)) +
                              ": only a PLANNED or APPROVED segment can be approved");
  }
  ApprovalRecord a;
  a.operator_name = operator_name;
  a.decided_at = clock_.Now();
  a.expires_at = a.decided_at + FromSeconds(valid_for_s);
  a.hash = hash;
  s.approval = a;
  s.status = SegmentStatus::kApproved;
  return a;
}

Result<ApprovalRecord> PlanBook::Reject(int64_t plan_id, int32_t index,
                                        const std::string& operator_name,
                                        const std::string& reason) {
  if (operator_name.empty()) return InvalidArgument("operator_name: empty (who rejects?)");
  std::lock_guard lock(mutex_);
  auto found = FindLocked(plan_id, index);
  if (!found.ok()) return found.error();
  PlannedSegment& s = **found;
  if (s.status == SegmentStatus::kExecuting || s.status == SegmentStatus::kDone ||
      s.status == SegmentStatus::kStopped) {
    return FailedPrecondition(Name(plan_id, index) + " is " + std::string(ToString(s.status)) +
                              ": it can no longer be rejected");
  }
  ApprovalRecord a;
  a.operator_name = operator_name;
  a.decided_at = clock_.Now();
  a.hash = s.hash;
  a.rejected = true;
  a.reason = reason;
  s.approval = a;
  s.status = SegmentStatus::kRejected;
  return a;
}

Result<PlannedSegment> PlanBook::CheckExecutable(int64_t plan_id, int32_t index, uint64_t hash,
                                                 const ExecutionChecks& checks) const {
  std::lock_guard lock(mutex_);
  auto found = FindLocked(plan_id, index);
  if (!found.ok()) return found.error();
  const PlannedSegment& s = **found;
  const KeptPlan& plan = plans_.at(plan_id == 0 ? current_ : plan_id);
  const std::string name = Name(plan.plan_id, index);
  if (s.status == SegmentStatus::kRejected) {
    return FailedPrecondition(name + " was rejected by " + s.approval->operator_name +
                              (s.approval->reason.empty() ? "" : ": " + s.approval->reason));
  }
  if (s.status == SegmentStatus::kPlanned || !s.approval) {
    return FailedPrecondition(name + " is unapproved: ApproveSegment first");
  }
  if (s.status != SegmentStatus::kApproved) {
    return FailedPrecondition(name + " is " + std::string(ToString(s.status)) +
                              ": an approval is good for one execution");
  }
  if (hash != s.approval->hash) {
    return FailedPrecondition(name + " is altered: segment_hash " + Hex(hash) +
                              " is not the approved " + Hex(s.approval->hash));
  }
  if (checks.map_version != plan.map_version) {
    return FailedPrecondition(name + " is stale: the map changed from version " +
                              std::to_string(plan.map_version) + " to " +
                              std::to_string(checks.map_version) + " since the plan; plan again");
  }
  const double off = (checks.rover_xy - Eigen::Vector2d(s.start.x_m, s.start.y_m)).norm();
  if (off > checks.start_tolerance_m) {
    return FailedPrecondition(name + " is stale: the rover is " + Fixed(off, 2) +
                              " m from the segment's start (tolerance " +
                              Fixed(checks.start_tolerance_m, 2) + " m); plan again");
  }
  const Time now = clock_.Now();
  if (now >= s.approval->expires_at) {
    return FailedPrecondition(
        name + " approval expired " + Fixed(ToSeconds(now - s.approval->expires_at), 1) +
        " s ago (approved by " + s.approval->operator_name + "); approve it again");
  }
  return s;
}

Result<Time> PlanBook::ApprovalExpiry(int64_t plan_id, int32_t index) const {
  std::lock_guard lock(mutex_);
  auto found = FindLocked(plan_id, index);
  if (!found.ok()) return found.error();
  if (!(*found)->approval || (*found)->approval->rejected) {
    return FailedPrecondition(Name(plan_id, index) + " is not approved");
  }
  return (*found)->approval->expires_at;
}

Status PlanBook::SetStatus(int64_t plan_id, int32_t index, SegmentStatus status,
                           const std::string& outcome) {
  std::lock_guard lock(mutex_);
  auto found = FindLocked(plan_id, index);
  if (!found.ok()) return found.error();
  (*found)->status = status;
  if (!outcome.empty()) (*found)->outcome = outcome;
  return Status::Ok();
}

}  // namespace terramesh::rover
