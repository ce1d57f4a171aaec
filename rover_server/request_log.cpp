#include "rover_server/request_log.hpp"

#include <chrono>
#include <utility>

#include "common/core/text.hpp"

namespace terramesh::rover {

RequestLog::Ticket::Ticket(Ticket&& other) noexcept
    : log_(other.log_), key_(std::move(other.key_)), replay_(std::move(other.replay_)) {
  other.log_ = nullptr;
}

RequestLog::Ticket::~Ticket() {
  if (log_ != nullptr) log_->Finish(key_, std::nullopt);
}

void RequestLog::Ticket::Finish(RecordedOutcome outcome) {
  if (log_ != nullptr) log_->Finish(key_, std::move(outcome));
  log_ = nullptr;
}

Result<RequestLog::Ticket> RequestLog::Begin(const RequestKey& request, double wait_s) {
  Ticket ticket;
  if (request.request_id.empty()) return ticket;  // not deduplicated: log_ stays null
  // '\0' cannot occur in a checked scope, method or id, so keys of different parts never meet.
  std::string key = request.scope;
  key += '\0';
  key += request.method;
  key += '\0';
  key += request.request_id;
  std::unique_lock lock(mutex_);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (true) {
    auto it = entries_.find(key);
    if (it == entries_.end()) break;
    if (it->second.digest != request.digest) {
      return AlreadyExists(request.method + " request_id " + Quote(request.request_id) +
                           " was already used by " + Quote(request.scope) +
                           " for a different request; use a new id for a new request");
    }
    if (!it->second.running) {
      ++replays_;
      ticket.replay_ = it->second.outcome;
      return ticket;
    }
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout) {
      return Unavailable(request.method + " request_id " + Quote(request.request_id) +
                         ": the first call with this id is still running");
    }
  }
  Entry entry;
  entry.digest = request.digest;
  entries_.emplace(key, std::move(entry));
  ticket.log_ = this;
  ticket.key_ = std::move(key);
  return ticket;
}

void RequestLog::Finish(const std::string& key, std::optional<RecordedOutcome> outcome) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(key);
  if (it != entries_.end()) {
    if (outcome) {
      Entry& e = it->second;
      e.running = false;
      e.outcome = std::move(*outcome);
      e.bytes = key.size() + e.digest.size() + e.outcome.response.size() +
                e.outcome.error.message.size() + sizeof(Entry);
      bytes_ += e.bytes;
      order_.push_back(key);
      while (!order_.empty() && (order_.size() > capacity_ || bytes_ > max_bytes_)) {
        auto old = entries_.find(order_.front());
        if (old != entries_.end()) {
          bytes_ -= old->second.bytes;
          entries_.erase(old);
        }
        order_.pop_front();
      }
    } else {
      entries_.erase(it);
    }
  }
  changed_.notify_all();
}

size_t RequestLog::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

size_t RequestLog::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

int64_t RequestLog::replays() const {
  std::lock_guard lock(mutex_);
  return replays_;
}

}  // namespace terramesh::rover
