// Idempotent mutating calls (docs/api.md, "Request ids"). A request id belongs to its caller:
// the key is (scope, method, request_id), where the scope is the caller's principal (plus, for
// calls on a lease or an E-stop, the epoch they act on). The first call with a key runs; a retry
// with the same request (the same digest) gets the first call's outcome instead of running again,
// and waits while the first still runs; the same key with a different request is refused
// (AlreadyExists). Only outcomes of calls that ran are kept: a refusal of the caller's
// credentials, role, lease or arguments is never recorded, so a corrected retry runs. The newest
// outcomes are kept within `capacity` entries and `max_bytes`. An empty request_id is never
// deduplicated. Plain C++: the handlers store serialized protobuf messages as bytes.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "common/core/error.hpp"

namespace terramesh::rover {

struct RecordedOutcome {
  bool ok = true;
  Error error;           // when !ok
  std::string response;  // serialized response (or the stream's last message) when ok

  static RecordedOutcome Success(std::string response) {
    RecordedOutcome o;
    o.response = std::move(response);
    return o;
  }
  static RecordedOutcome Failure(Error error) {
    RecordedOutcome o;
    o.ok = false;
    o.error = std::move(error);
    return o;
  }
};

struct RequestKey {
  std::string scope;       // the caller's principal, e.g. "alice" or "alice/lease 3"
  std::string method;      // "PlanPath"
  std::string request_id;  // the caller's id (empty: not deduplicated)
  std::string digest;      // of the request without its id
};

class RequestLog {
 public:
  explicit RequestLog(size_t capacity = 4096, size_t max_bytes = size_t{64} << 20)
      : capacity_(capacity), max_bytes_(max_bytes) {}

  // A ticket to run the request, or the outcome of an earlier call with the same key.
  class Ticket {
   public:
    Ticket() = default;
    Ticket(Ticket&& other) noexcept;
    Ticket& operator=(Ticket&&) = delete;
    Ticket(const Ticket&) = delete;
    ~Ticket();  // a ticket dropped without Finish lets the next retry run (the call died)

    // Set when an earlier call already finished: reply with this, do not run.
    const std::optional<RecordedOutcome>& replay() const { return replay_; }
    void Finish(RecordedOutcome outcome);

   private:
    friend class RequestLog;
    RequestLog* log_ = nullptr;
    std::string key_;
    std::optional<RecordedOutcome> replay_;
  };

  // Blocks while a call with the same key runs (at most wait_s; then Unavailable). AlreadyExists
  // when the key was used for a different request.
  Result<Ticket> Begin(const RequestKey& key, double wait_s = 600.0);

  size_t size() const;
  size_t bytes() const;
  int64_t replays() const;

 private:
  struct Entry {
    bool running = true;
    std::string digest;
    RecordedOutcome outcome;
    size_t bytes = 0;
  };
  void Finish(const std::string& key, std::optional<RecordedOutcome> outcome);

  const size_t capacity_;
  const size_t max_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, Entry> entries_;
  std::deque<std::string> order_;  // finished keys, oldest first
  size_t bytes_ = 0;               // of the finished entries
  int64_t replays_ = 0;
};

}  // namespace terramesh::rover
