// Wall clocks for the rover's network-facing timeouts (lease, link watchdog, approval expiry,
// real-device silence). Rover time (the control loop's, simulated and possibly accelerated) is
// separate: ControlLoop::Now(). An interface so tests step time by hand.
#pragma once

#include <atomic>

#include "common/core/time.hpp"

namespace terramesh::rover {

class WallClock {
 public:
  virtual ~WallClock() = default;
  virtual Time Now() const = 0;
};

// The system clock (Unix time).
class SystemWallClock final : public WallClock {
 public:
  Time Now() const override { return terramesh::Now(); }
};

// A clock that moves only when told to; thread-safe.
class ManualWallClock final : public WallClock {
 public:
  explicit ManualWallClock(Time start = FromUnixNanos(1'700'000'000'000'000'000))
      : ns_(ToUnixNanos(start)) {}
  Time Now() const override { return FromUnixNanos(ns_.load()); }
  void Advance(double seconds) { ns_ += FromSeconds(seconds).count(); }

 private:
  std::atomic<int64_t> ns_;
};

// The process's system clock.
const WallClock& DefaultWallClock();

}  // namespace terramesh::rover
