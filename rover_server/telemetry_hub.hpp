// Telemetry fan-out (docs/api.md, "StreamTelemetry"): one publisher (the rover's sampler) offers
// every sample to every subscription; each subscription keeps the samples due at its own rate in
// its own bounded queue and drops its oldest when full, so a slow reader never blocks the
// publisher or the other readers. Events are queued per subscription too and ride on the next
// sample it pops. Plain C++, thread-safe.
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
#include "rover_server/state_machine.hpp"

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

  class Subscription {
   public:
    Subscription(double rate_hz, size_t depth) : period_s_(1.0 / rate_hz), depth_(depth) {}
    // The next sample, waiting up to `timeout`; nullopt on timeout or once closed.
    std::optional<TelemetrySample> Pop(std::chrono::milliseconds timeout);
    void Close();
    int64_t dropped() const;
    size_t queued() const;

   private:
    friend class TelemetryHub;
    void Offer(const TelemetrySample& sample);
    void OfferEvent(const RoverEventRecord& event);

    const double period_s_;
    const size_t depth_;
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
  // `max_subscriptions` are already live.
  std::shared_ptr<Subscription> Subscribe(double rate_hz, size_t depth,
                                          size_t max_subscriptions = SIZE_MAX);
  // Offers the sample (sampled at sample.wall) to every live subscription that is due.
  void Publish(const TelemetrySample& sample);
  void PublishEvent(const RoverEventRecord& event);
  // Closes every subscription (shutdown).
  void CloseAll();
  size_t subscribers() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<Subscription>> subscriptions_;
};

}  // namespace terramesh::rover
