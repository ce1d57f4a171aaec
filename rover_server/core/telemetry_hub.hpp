// Telemetry fan-out (docs/api.md, "StreamTelemetry"): one publisher (the rover's sampler, or the
// lockstep control loop) offers every sample to every subscription; each subscription keeps the
// samples due at its own rate in its own bounded queue and drops its oldest when full, so a slow
// reader never blocks the publisher or the other readers. A lossless subscription (lockstep: a
// mission runner that archives every sample) is waited for instead (WaitForLosslessRoom, bounded).
// Rates are in wall time, or in rover time on the lockstep clock (rover_time_rates). Events are
// queued per subscription too and ride on the next sample it pops. Plain C++, thread-safe.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/core/pose.hpp"
#include "common/core/time.hpp"
#include "common/localization/health_policy.hpp"
#include "rover_server/core/state_machine.hpp"

namespace terramesh::rover {

struct RoverEventRecord {
  int64_t sequence = 0;
  Time stamp{};  // rover time
  std::string kind;
  RoverState from = RoverState::kIdle;  // for kind "state"
  RoverState to = RoverState::kIdle;
  std::string message;
};

struct TelemetrySample {
  int64_t sequence = 0;  // per subscription, set when popped
  Time stamp{};          // rover time
  Time wall{};           // wall clock when sampled
  RoverState state = RoverState::kIdle;
  Pose3 T_map_base_estimated = Pose3::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::optional<Pose3> T_map_base_true;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  double v_commanded_mps = 0.0, omega_commanded_radps = 0.0;
  double v_measured_mps = 0.0, omega_measured_radps = 0.0;
  double cross_track_m = 0.0, progress_m = 0.0, segment_length_m = 0.0;
  double rho_m = 0.0, alpha_rad = 0.0, beta_rad = 0.0;
  int64_t plan_id = 0;
  int32_t segment_index = -1;
  bool estop_latched = false;
  localization::LocalizationHealth localization_health;
  std::vector<RoverEventRecord> events;  // since this subscription's previous sample
  int64_t dropped = 0;                   // by this subscription so far
};

class TelemetryHub {
 public:
  static constexpr double kMaxRateHz = 50.0;
  static constexpr size_t kMaxEventsQueued = 1024;

  explicit TelemetryHub(bool rover_time_rates = false) : rover_time_rates_(rover_time_rates) {}

  class Subscription {
   public:
    Subscription(double rate_hz, size_t depth, bool lossless, bool rover_time, TelemetryHub* hub)
        : period_s_(1.0 / rate_hz),
          depth_(depth),
          lossless_(lossless),
          rover_time_(rover_time),
          hub_(hub) {}
    // The next sample, waiting up to `timeout`; nullopt on timeout or once closed.
    std::optional<TelemetrySample> Pop(std::chrono::milliseconds timeout);
    void Close();
    int64_t dropped() const;
    size_t queued() const;

    bool lossless() const { return lossless_; }

   private:
    friend class TelemetryHub;
    // force: offered whatever the rate (the first sample of a stream, the lockstep idle sample).
    void Offer(const TelemetrySample& sample, bool force = false);
    void OfferEvent(const RoverEventRecord& event);
    bool Full() const;

    const double period_s_;
    const size_t depth_;
    const bool lossless_;
    const bool rover_time_;
    TelemetryHub* hub_;  // notified when a lossless queue gains room
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<TelemetrySample> queue_;
    std::deque<RoverEventRecord> events_;
    std::optional<Time> next_due_;
    int64_t dropped_ = 0;
    int64_t sequence_ = 0;
    bool closed_ = false;
  };

  // rate_hz in (0, kMaxRateHz], depth >= 1 (TM_CHECK: the handler validates requests). Null when
  // `max_subscriptions` are already live. `first`, when given, is the stream's first sample (the
  // rover now), queued before the subscription can see any later one.
  std::shared_ptr<Subscription> Subscribe(double rate_hz, size_t depth,
                                          size_t max_subscriptions = SIZE_MAX,
                                          bool lossless = false,
                                          const std::optional<TelemetrySample>& first = {});
  // Offers the sample to every live subscription that is due (force: to every one).
  void Publish(const TelemetrySample& sample, bool force = false);
  // Waits (at most `timeout`) until every lossless subscription has room for one more sample;
  // false when one stayed full (its next sample will then drop its oldest, and count it).
  bool WaitForLosslessRoom(std::chrono::milliseconds timeout);
  void PublishEvent(const RoverEventRecord& event);
  // Closes every subscription (shutdown).
  void CloseAll();
  size_t subscribers() const;

 private:
  void NoteRoom();

  const bool rover_time_rates_;
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<Subscription>> subscriptions_;
  std::mutex room_mutex_;
  std::condition_variable room_cv_;
};

}  // namespace terramesh::rover
