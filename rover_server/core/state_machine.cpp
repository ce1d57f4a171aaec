#include "rover_server/core/state_machine.hpp"

#include <utility>

namespace terramesh::rover {

std::string_view ToString(RoverState state) {
  switch (state) {
    case RoverState::kIdle:
      return "IDLE";
    case RoverState::kScanning:
      return "SCANNING";
    case RoverState::kMapping:
      return "MAPPING";
    case RoverState::kLocalizing:
      return "LOCALIZING";
    case RoverState::kPlanning:
      return "PLANNING";
    case RoverState::kAwaitingApproval:
      return "AWAITING_APPROVAL";
    case RoverState::kDriving:
      return "DRIVING";
    case RoverState::kEStopped:
      return "E_STOPPED";
    case RoverState::kFault:
      return "FAULT";
  }
  return "?";
}

std::string_view ToString(Activity activity) {
  switch (activity) {
    case Activity::kScan:
      return "scan";
    case Activity::kMesh:
      return "mesh";
    case Activity::kLocalize:
      return "localize";
    case Activity::kPlan:
      return "plan";
    case Activity::kDrive:
      return "drive";
  }
  return "?";
}

RoverState StateOf(Activity activity) {
  switch (activity) {
    case Activity::kScan:
      return RoverState::kScanning;
    case Activity::kMesh:
      return RoverState::kMapping;
    case Activity::kLocalize:
      return RoverState::kLocalizing;
    case Activity::kPlan:
      return RoverState::kPlanning;
    case Activity::kDrive:
      return RoverState::kDriving;
  }
  return RoverState::kIdle;
}

bool AllowedWhileEStopped(Activity /*activity*/) { return false; }

bool AllowedInFault(Activity activity) {
  return activity != Activity::kDrive && activity != Activity::kScan;
}

StateMachine::Guard& StateMachine::Guard::operator=(Guard&& other) noexcept {
  if (this != &other) {
    Release();
    machine_ = other.machine_;
    other.machine_ = nullptr;
  }
  return *this;
}

void StateMachine::Guard::Release() {
  if (machine_ != nullptr) machine_->End();
  machine_ = nullptr;
}

void StateMachine::SetListener(Listener listener) {
  std::lock_guard lock(mutex_);
  listener_ = std::move(listener);
}

RoverState StateMachine::ShownLocked() const {
  if (estop_) return RoverState::kEStopped;
  if (fault_) return RoverState::kFault;
  if (activity_) return StateOf(*activity_);
  return plan_pending_ ? RoverState::kAwaitingApproval : RoverState::kIdle;
}

std::string StateMachine::ReasonLocked() const {
  if (estop_) return *estop_;
  if (fault_) return *fault_;
  if (activity_) return activity_what_;
  return plan_pending_ ? "a plan's segments wait for approval" : "";
}

void StateMachine::Notify(RoverState before, std::unique_lock<std::mutex>& lock) {
  const RoverState after = ShownLocked();
  if (after == before || !listener_) return;
  Listener listener = listener_;
  const std::string why = ReasonLocked();
  lock.unlock();
  listener(before, after, why);
}

Result<StateMachine::Guard> StateMachine::Begin(Activity activity, const std::string& what) {
  std::unique_lock lock(mutex_);
  const RoverState shown = ShownLocked();
  const std::string cannot =
      ": cannot start " + std::string(ToString(activity)) + " (" + what + ")";
  if (estop_ && !AllowedWhileEStopped(activity)) {
    return FailedPrecondition("the rover is E_STOPPED (" + *estop_ + "): ClearEmergencyStop first" +
                              cannot);
  }
  if (fault_ && !AllowedInFault(activity)) {
    return FailedPrecondition("the rover is in FAULT (" + *fault_ + ")" + cannot);
  }
  if (activity_) {
    return FailedPrecondition("the rover is " + std::string(ToString(StateOf(*activity_))) + " (" +
                              activity_what_ + ")" + cannot);
  }
  activity_ = activity;
  activity_what_ = what;
  Notify(shown, lock);
  return Guard(this);
}

void StateMachine::End() {
  std::unique_lock lock(mutex_);
  const RoverState shown = ShownLocked();
  activity_.reset();
  activity_what_.clear();
  Notify(shown, lock);
}

void StateMachine::SetEStop(std::optional<std::string> why) {
  std::unique_lock lock(mutex_);
  const RoverState shown = ShownLocked();
  estop_ = std::move(why);
  Notify(shown, lock);
}

void StateMachine::SetFault(std::optional<std::string> what) {
  std::unique_lock lock(mutex_);
  const RoverState shown = ShownLocked();
  fault_ = std::move(what);
  Notify(shown, lock);
}

void StateMachine::SetPlanPending(bool pending) {
  std::unique_lock lock(mutex_);
  const RoverState shown = ShownLocked();
  plan_pending_ = pending;
  Notify(shown, lock);
}

RoverState StateMachine::state() const {
  std::lock_guard lock(mutex_);
  return ShownLocked();
}

std::string StateMachine::reason() const {
  std::lock_guard lock(mutex_);
  return ReasonLocked();
}

bool StateMachine::estopped() const {
  std::lock_guard lock(mutex_);
  return estop_.has_value();
}

bool StateMachine::faulted() const {
  std::lock_guard lock(mutex_);
  return fault_.has_value();
}

std::optional<Activity> StateMachine::activity() const {
  std::lock_guard lock(mutex_);
  return activity_;
}

}  // namespace terramesh::rover
