#include "rover_server/core/telemetry_hub.hpp"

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
  if (lossless_) {
    lock.unlock();
    hub_->NoteRoom();
  }
  return sample;
}

bool TelemetryHub::Subscription::Full() const {
  std::lock_guard lock(mutex_);
  return !closed_ && queue_.size() >= depth_;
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

void TelemetryHub::Subscription::Offer(const TelemetrySample& sample, bool force) {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  // Due at this subscription's rate: keep the cadence, but never bank more than one period.
  const Time at = rover_time_ ? sample.stamp : sample.wall;
  if (!force && next_due_ && at < *next_due_) return;
  const Duration period = FromSeconds(period_s_);
  if (force) {
    next_due_ = at + period;
  } else {
    next_due_ = next_due_ ? std::max(*next_due_ + period, at) : at + period;
  }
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

std::shared_ptr<TelemetryHub::Subscription> TelemetryHub::Subscribe(
    double rate_hz, size_t depth, size_t max_subscriptions, bool lossless,
    const std::optional<TelemetrySample>& first) {
  TM_CHECK(rate_hz > 0.0 && rate_hz <= kMaxRateHz) << "rate_hz=" << rate_hz;
  TM_CHECK(depth >= 1) << "depth=" << depth;
  std::lock_guard lock(mutex_);
  std::erase_if(subscriptions_, [](const std::weak_ptr<Subscription>& w) { return w.expired(); });
  if (subscriptions_.size() >= max_subscriptions) return nullptr;
  auto sub = std::make_shared<Subscription>(rate_hz, depth, lossless, rover_time_rates_, this);
  if (first) sub->Offer(*first, /*force=*/true);
  subscriptions_.push_back(sub);
  return sub;
}

void TelemetryHub::NoteRoom() {
  { std::lock_guard lock(room_mutex_); }
  room_cv_.notify_all();
}

bool TelemetryHub::WaitForLosslessRoom(std::chrono::milliseconds timeout) {
  std::vector<std::shared_ptr<Subscription>> lossless;
  {
    std::lock_guard lock(mutex_);
    for (const auto& weak : subscriptions_) {
      if (auto sub = weak.lock(); sub && sub->lossless()) lossless.push_back(std::move(sub));
    }
  }
  if (lossless.empty()) return true;
  const auto room = [&] {
    for (const auto& sub : lossless) {
      if (sub->Full()) return false;
    }
    return true;
  };
  std::unique_lock lock(room_mutex_);
  return room_cv_.wait_for(lock, timeout, room);
}

void TelemetryHub::Publish(const TelemetrySample& sample, bool force) {
  std::lock_guard lock(mutex_);
  std::erase_if(subscriptions_, [](const std::weak_ptr<Subscription>& w) { return w.expired(); });
  for (const auto& weak : subscriptions_) {
    if (auto sub = weak.lock()) sub->Offer(sample, force);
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
