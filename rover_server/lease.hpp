// The motion lease (docs/api.md, "Lease"): one holder at a time; a lease is an unguessable id
// plus an epoch that counts the grants, renewed by keep-alive, lost after timeout_s of wall time
// without one. Only the holder may approve, reject, execute or clear an E-stop. Thread-safe.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "common/core/error.hpp"
#include "common/core/time.hpp"
#include "rover_server/clock.hpp"

namespace terramesh::rover {

struct LeaseConfig {
  double timeout_s = 10.0;  // wall seconds without RenewLease before the lease is lost
  Status Validate() const;
};

struct Lease {
  std::string id;  // 32 hex digits from std::random_device
  uint64_t epoch = 0;
};

struct LeaseGrant {
  Lease lease;
  double timeout_s = 0.0;
  double expires_in_s = 0.0;
  bool retry = false;         // the holder's retry of the request that took this lease
  std::string broken_holder;  // break_existing: whose lease was ended (empty: none)
};

struct LeaseStatus {
  bool held = false;  // granted, not returned, not expired
  std::string holder;
  uint64_t epoch = 0;  // of the current or last lease (0: never granted)
  double expires_in_s = 0.0;
  double timeout_s = 0.0;
};

class LeaseManager {
 public:
  LeaseManager(const LeaseConfig& config, const WallClock& clock);

  // FailedPrecondition while another lease is held ("held by ops (epoch 3) for 7.5 s more");
  // InvalidArgument for an empty holder. A retry by the holder with the request id that took the
  // current lease gets that lease again (its own token; no new epoch). With break_existing, a
  // lease held by someone else is ended and a new one granted (the caller checks the role).
  Result<LeaseGrant> Acquire(const std::string& holder, const std::string& request_id = "",
                             bool break_existing = false);
  Result<LeaseGrant> Renew(const Lease& lease);
  Status Return(const Lease& lease);

  // OK when `lease` is the current, unexpired lease. Otherwise FailedPrecondition naming why:
  // "no lease given", "stale lease: epoch 1, the current lease is epoch 2", "lease epoch 2
  // expired 1.3 s ago", "lease epoch 2 was returned", "unknown lease id for epoch 2".
  Status Check(const Lease& lease) const;
  // Whether a lease is held and unexpired now (the executor stops when it is not).
  bool Held() const;
  LeaseStatus status() const;

 private:
  Status CheckLocked(const Lease& lease, Time now) const;

  const LeaseConfig config_;
  const WallClock& clock_;
  mutable std::mutex mutex_;
  Lease current_;
  std::string holder_;
  std::string acquired_by_request_;  // the request id that took the current lease
  Time expires_{};
  bool returned_ = true;  // no lease before the first grant
};

}  // namespace terramesh::rover
