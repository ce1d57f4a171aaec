// An in-process rover behind the RoverLink interface, for the mission runner's unit tests only
// (the real thing is tested against a real rover_server in mission_cli_test.cpp). A kinematic
// rover on a flat 120 m x 120 m world that drives each segment exactly to its end, with the
// rover server's contract where the runner depends on it: request ids (a retry with the same id
// returns the first answer and does nothing twice), the lease (id + epoch, returned / replaced),
// approval before execution, segment hashes, and a clock that restarts with the server.
// Faults: a call's reply lost (before or after the rover did the work), the server restarting,
// the link down for a number of reconnection attempts, connections refused.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "ground_app/link/rover_link.hpp"

namespace terramesh::test {

struct FakeRoverConfig {
  double start_x_m = 10.0, start_y_m = 10.0, start_yaw_rad = 0.0;
  double segment_slope_rad = 0.1;  // every planned segment's max slope
  double speed_mps = 0.25;         // rover seconds per metre driven: 1 / speed
  double telemetry_dt_s = 2.0;     // rover seconds between telemetry samples while driving
  double drive_error_m = 0.0;      // the truth ends this far left of each segment's end
  // A rover that answers with another plan than the one asked for (a planted or mixed-up one):
  // its goal (and, with start_offset_m, its start) moved this far east.
  double plan_goal_offset_m = 0.0;
  double plan_start_offset_m = 0.0;
};

enum class Fault {
  kReplyLostBefore,  // the call never reached the rover
  kReplyLostAfter,   // the rover did it; the answer was lost
  kRestart,          // the server restarts instead of answering (state gone, pose kept)
};

class FakeRover {
 public:
  explicit FakeRover(FakeRoverConfig config = {});

  // The `nth` (1-based) call of `method` ("AcquireScan", "PlanPath", "ExecuteSegment", ...) gets
  // the fault.
  void InjectFault(const std::string& method, int nth, Fault fault);
  // The next `attempts` reconnection waits fail (a link that stays down).
  void LinkDownFor(int attempts);
  // The next `n` connection attempts are refused.
  void RefuseConnections(int n);

  // What the rover did (counted across restarts).
  int scans_taken() const;
  int executions_driven() const;
  int plans_made() const;
  int telemetry_pushed() const;
  int restarts() const;
  int calls(const std::string& method) const;
  Eigen::Vector3d pose() const;  // x, y, yaw
  double odometer_m() const;

  Result<std::unique_ptr<ground::RoverLink>> Connect(const std::string& address);

 private:
  friend class FakeRoverLink;
  friend class FakeTelemetryStream;
  struct Plan {
    ground::PlanReport report;
    std::map<int32_t, std::string> status;  // by segment: approved, rejected, done
  };
  struct Stream {
    std::vector<ground::TelemetryReport> samples;
    bool closed = false;
  };

  // Counts the call and applies its fault. kOk: go on; otherwise the reply to give.
  enum class Gate { kGo, kLostBefore, kLostAfter, kRestart };
  Gate Enter(const std::string& method);
  void RestartLocked();
  Status CheckLease(const ground::LeaseToken& lease) const;
  Time RoverTime() const { return FromUnixNanos(static_cast<int64_t>(t_s_ * 1e9)); }
  void PushTelemetry(ground::RoverState state);
  Pose3 PoseNow() const;

  mutable std::mutex mutex_;
  FakeRoverConfig config_;
  std::map<std::pair<std::string, int>, Fault> faults_;
  std::map<std::string, int> calls_;
  int link_down_ = 0, refuse_ = 0;
  int scans_taken_ = 0, executions_ = 0, plans_made_ = 0, telemetry_pushed_ = 0, restarts_ = 0;
  double x_, y_, yaw_, odometer_ = 0.0, truth_offset_m_ = 0.0;

  // Server state (lost on restart).
  double t_s_ = 0.0;
  int64_t next_scan_ = 1, next_plan_ = 1, map_version_ = 1;
  std::map<int64_t, Scan> scans_;
  std::map<int64_t, Pose3> scan_poses_;
  std::map<int64_t, Plan> plans_;
  std::map<std::string, int64_t> scan_requests_, plan_requests_;
  std::set<std::string> mesh_requests_, localize_requests_;
  std::map<std::string, ground::ApprovalReport> approval_requests_;
  std::map<std::string, ground::ExecutionReport> execution_requests_;
  std::map<std::string, ground::LeaseToken> lease_requests_;
  ground::LeaseToken lease_;
  bool lease_held_ = false;
  uint64_t epoch_ = 0;
  int64_t event_sequence_ = 0;
  std::vector<std::shared_ptr<Stream>> streams_;
};

}  // namespace terramesh::test
