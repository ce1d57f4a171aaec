#include "rover_server/telemetry_hub.hpp"

#include <algorithm>

#include "common/core/check.hpp"

namespace terramesh::rover {

std::optional<TelemetrySample> TelemetryHub::Subscription::Pop(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  if (!ready_.wait_for(lock, timeout, [this] { return closed_ || !queue_.empty(); })) {
    return std::nullopt;
  }
  if (queue_.empty()) return std::nullopt;  // closed
  TelemetrySample sample = std::move(queue_.front());
  queue_.pop_front();
  sample.sequence = ++sequence_;
  sample.dropped = dropped_;
  sample.events.assign(events_.begin(), events_.end());
  events_.clear();
  return sample;
}

void TelemetryHub::Subscription::Close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  ready_.notify_all();
}

int64_t TelemetryHub::Subscription::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

size_t TelemetryHub::Subscription::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

void TelemetryHub::Subscription::Offer(const TelemetrySample& sample) {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  // Due at this subscription's rate: keep the cadence, but never bank more than one period.
  if (next_due_ && sample.wall < *next_due_) return;
  const Duration period = FromSeconds(period_s_);
  next_due_ = next_due_ ? std::max(*next_due_ + period, sample.wall) : sample.wall + period;
  if (queue_.size() >= depth_) {
    // The oldest sample is dropped; the sequence gap tells the reader.
    queue_.pop_front();
    ++dropped_;
    ++sequence_;
  }
  queue_.push_back(sample);
  ready_.notify_one();
}

void TelemetryHub::Subscription::OfferEvent(const RoverEventRecord& event) {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  if (events_.size() >= kMaxEventsQueued) events_.pop_front();
  events_.push_back(event);
}

std::shared_ptr<TelemetryHub::Subscription> TelemetryHub::Subscribe(double rate_hz, size_t depth,
                                                                    size_t max_subscriptions) {
  TM_CHECK(rate_hz > 0.0 && rate_hz <= kMaxRateHz) << "rate_hz=" << rate_hz;
  TM_CHECK(depth >= 1) << "depth=" << depth;
  std::lock_guard lock(mutex_);
  std::erase_if(subscriptions_, [](const std::weak_ptr<Subscription>& w) { return w.expired(); });
  if (subscriptions_.size() >= max_subscriptions) return nullptr;
  auto sub = std::make_shared<Subscription>(rate_hz, depth);
  subscriptions_.push_back(sub);
  return sub;
}

void TelemetryHub::Publish(const TelemetrySample& sample) {
  std::lock_guard lock(mutex_);
  std::erase_if(subscriptions_, [](const std::weak_ptr<Subscription>& w) { return w.expired(); });
  for (const auto& weak : subscriptions_) {
    if (auto sub = weak.lock()) sub->Offer(sample);
  }
}

void TelemetryHub::PublishEvent(const RoverEventRecord& event) {
  std::lock_guard lock(mutex_);
  for (const auto& weak : subscriptions_) {
    if (auto sub = weak.lock()) sub->OfferEvent(event);
  }
}

void TelemetryHub::CloseAll() {
  std::lock_guard lock(mutex_);
  for (const auto& weak : subscriptions_) {
    if (auto sub = weak.lock()) sub->Close();
  }
}

size_t TelemetryHub::subscribers() const {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (const auto& weak : subscriptions_) n += weak.expired() ? 0 : 1;
  return n;
}

}  // namespace terramesh::rover
