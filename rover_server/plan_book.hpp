// Kept plans, their segments and the operators' approvals (docs/api.md, "Approvals"). An approval
// is pinned to the segment's hash: 64-bit FNV-1a over the plan's map version, its cost profile,
// the segment's waypoints and its start pose, in a fixed little-endian byte layout. Execution is
// refused, naming which check failed, for a segment that is unapproved, rejected, altered (the
// hash asked for is not the approved one), stale (the map changed since the plan, or the rover is
// not at the segment's start) or expired. Thread-safe; plain C++.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/core/time.hpp"
#include "common/guidance/astolfi.hpp"
#include "common/planning/search.hpp"
#include "rover_server/clock.hpp"

namespace terramesh::rover {

enum class SegmentStatus { kPlanned, kApproved, kRejected, kExecuting, kDone, kStopped };
std::string_view ToString(SegmentStatus status);

struct ApprovalRecord {
  std::string operator_name;
  Time decided_at{};  // wall clock
  Time expires_at{};  // wall clock; unused for a rejection
  uint64_t hash = 0;
  bool rejected = false;
  std::string reason;  // for a rejection
};

struct PlannedSegment {
  int32_t index = 0;
  std::vector<Eigen::Vector3d> waypoints;  // map frame, start to end
  double length_m = 0.0;
  double cost = 0.0;
  double max_slope_rad = 0.0;
  guidance::Pose2 start;  // where the rover must stand (x, y) and its heading then
  guidance::Pose2 end;    // the end pose the follower drives to
  double end_z_m = 0.0;
  uint64_t hash = 0;  // SegmentHash of this segment in its plan
  SegmentStatus status = SegmentStatus::kPlanned;
  std::optional<ApprovalRecord> approval;  // an approval or a rejection
  std::string outcome;                     // how driving ended (kDone / kStopped)
};

struct KeptPlan {
  int64_t plan_id = 0;
  int64_t map_version = 0;
  std::string cost_profile;  // planning::CostProfile::ToString()
  guidance::Pose2 start;
  double start_z_m = 0.0;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> waypoints;
  std::vector<Eigen::Vector3d> raw_waypoints;
  std::vector<PlannedSegment> segments;
  double length_m = 0.0, raw_length_m = 0.0, cost = 0.0, max_slope_rad = 0.0;
  int64_t nodes_expanded = 0;
  int64_t map_faces = 0;
  double compute_s = 0.0;
  planning::SearchAlgorithm algorithm = planning::SearchAlgorithm::kBidirectionalAStar;
  planning::SearchDirection direction = planning::SearchDirection::kBoth;  // the one searched
  Time planned_at{};                                                       // rover time
  std::string planned_by;        // the principal who planned it
  bool two_person_rule = false;  // each segment needs an approver other than planned_by
};

// FNV-1a 64 over: map_version (int64), the cost profile's bytes with their length (uint64), the
// waypoint count (uint64) and each waypoint's x, y, z (float64), then start x, y, yaw (float64);
// all little-endian.
uint64_t SegmentHash(int64_t map_version, const std::string& cost_profile,
                     const std::vector<Eigen::Vector3d>& waypoints, const guidance::Pose2& start);

struct ExecutionChecks {
  int64_t map_version = 0;         // the rover's map now
  Eigen::Vector2d rover_xy{0, 0};  // the rover's estimated position now
  double start_tolerance_m = 1.0;  // how far from the segment's start the rover may stand
};

class PlanBook {
 public:
  explicit PlanBook(const WallClock& clock, size_t max_plans = 64)
      : clock_(clock), max_plans_(max_plans) {}

  // Keeps the plan (its id and the segments' hashes are assigned here) and makes it current;
  // older plans beyond max_plans are forgotten. Returns the kept plan.
  KeptPlan Add(KeptPlan plan);
  // plan_id 0: the current plan. NotFound for an unknown or forgotten plan.
  Result<KeptPlan> Get(int64_t plan_id) const;
  int64_t current_plan_id() const;
  // Whether the current plan has a segment still PLANNED or APPROVED.
  bool CurrentPlanPending() const;

  // FailedPrecondition for a hash that is not the segment's ("altered"), or a segment already
  // rejected, executing or finished; NotFound for an unknown plan or segment; InvalidArgument for
  // an empty operator name or a validity outside (0, 86400] s.
  Result<ApprovalRecord> Approve(int64_t plan_id, int32_t index, uint64_t hash,
                                 const std::string& operator_name, double valid_for_s);
  Result<ApprovalRecord> Reject(int64_t plan_id, int32_t index, const std::string& operator_name,
                                const std::string& reason);

  // The refusals of ExecuteSegment, in this order: unapproved, rejected, altered, stale map,
  // stale start, expired. On success returns the segment.
  Result<PlannedSegment> CheckExecutable(int64_t plan_id, int32_t index, uint64_t hash,
                                         const ExecutionChecks& checks) const;
  // When an approved segment's approval expires (wall clock).
  Result<Time> ApprovalExpiry(int64_t plan_id, int32_t index) const;

  Status SetStatus(int64_t plan_id, int32_t index, SegmentStatus status,
                   const std::string& outcome = "");

 private:
  Result<PlannedSegment*> FindLocked(int64_t plan_id, int32_t index);
  Result<const PlannedSegment*> FindLocked(int64_t plan_id, int32_t index) const;

  const WallClock& clock_;
  const size_t max_plans_;
  mutable std::mutex mutex_;
  std::map<int64_t, KeptPlan> plans_;
  int64_t next_id_ = 1;
  int64_t current_ = 0;
};

}  // namespace terramesh::rover
