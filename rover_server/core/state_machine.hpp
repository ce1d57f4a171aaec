// The rover's state machine (docs/api.md, "State machine"). One activity at a time (a scan, a
// meshing, a localisation, a plan, a drive) runs from IDLE or AWAITING_APPROVAL; a latched
// E-stop and a fault override what is shown and refuse what is unsafe. Refusals are
// FailedPrecondition errors naming the state and the reason. Thread-safe; plain C++.
#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "common/core/error.hpp"

namespace terramesh::rover {

enum class RoverState {
  kIdle,
  kScanning,
  kMapping,
  kLocalizing,
  kPlanning,
  kAwaitingApproval,
  kDriving,
  kEStopped,
  kFault,
};
std::string_view ToString(RoverState state);  // "IDLE", "SCANNING", ... as in the API

enum class Activity { kScan, kMesh, kLocalize, kPlan, kDrive };
std::string_view ToString(Activity activity);  // "scan", "mesh", ...
RoverState StateOf(Activity activity);

// Whether `activity` may start while the E-stop is latched / a fault is active. Motion and the
// (moving-mirror) LIDAR are refused in both; computation is refused only while E-stopped.
bool AllowedWhileEStopped(Activity activity);
bool AllowedInFault(Activity activity);

class StateMachine {
 public:
  // Called (outside the lock) with (from, to, why) on every change of the shown state.
  using Listener = std::function<void(RoverState, RoverState, const std::string&)>;
  void SetListener(Listener listener);

  // Ends the activity on destruction.
  class Guard {
   public:
    Guard() = default;
    Guard(Guard&& other) noexcept : machine_(other.machine_) { other.machine_ = nullptr; }
    Guard& operator=(Guard&& other) noexcept;
    Guard(const Guard&) = delete;
    Guard& operator=(const Guard&) = delete;
    ~Guard() { Release(); }
    void Release();

   private:
    friend class StateMachine;
    explicit Guard(StateMachine* machine) : machine_(machine) {}
    StateMachine* machine_ = nullptr;
  };

  // Starts an activity described by `what` ("scan 3"). FailedPrecondition: "the rover is
  // SCANNING (scan 3): cannot start plan" / "the rover is E_STOPPED (by ops: reason): ...".
  Result<Guard> Begin(Activity activity, const std::string& what);

  // The latched E-stop (why: who and the reason) and the fault (what failed); nullopt clears.
  void SetEStop(std::optional<std::string> why);
  void SetFault(std::optional<std::string> what);
  // Whether a current plan has segments waiting (rest in AWAITING_APPROVAL rather than IDLE).
  void SetPlanPending(bool pending);

  RoverState state() const;
  std::string reason() const;  // why it is in this state
  bool estopped() const;
  bool faulted() const;
  std::optional<Activity> activity() const;

 private:
  RoverState ShownLocked() const;
  std::string ReasonLocked() const;
  void End();
  // Runs the listener if the shown state changed since `before`.
  void Notify(RoverState before, std::unique_lock<std::mutex>& lock);

  mutable std::mutex mutex_;
  std::optional<Activity> activity_;
  std::string activity_what_;
  std::optional<std::string> estop_;
  std::optional<std::string> fault_;
  bool plan_pending_ = false;
  Listener listener_;
};

}  // namespace terramesh::rover
