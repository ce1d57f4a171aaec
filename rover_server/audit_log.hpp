// The rover's audit trail (docs/api.md, "Audit"): every mutating call, accepted or refused, and
// every refusal for credentials or role, with who made it, what it asked (a digest of the
// request) and how it ended. Bounded: the newest `capacity` records are kept, numbered without
// gaps so a reader sees what it missed. Plain C++; thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "common/api/identity.hpp"
#include "common/core/error.hpp"

namespace terramesh::rover {

struct AuditRecord {
  int64_t sequence = 0;    // 1, 2, ... per rover lifetime
  double rover_t_s = 0.0;  // rover time of the decision
  int64_t unix_ns = 0;     // wall clock of the decision
  std::string principal;   // the caller's name; empty when it could not be authenticated
  api::Role role = api::Role::kObserver;
  bool authenticated = false;
  api::AuthMethod method = api::AuthMethod::kInsecure;
  std::string peer;        // the transport's peer ("ipv4:127.0.0.1:40112")
  std::string rpc;         // "terramesh.v1.Planning.PlanPath"
  std::string request_id;  // as given (bounded; a refused oversized id is quoted)
  std::string digest;      // SHA-256 of the request (request id cleared), 64 hex digits
  std::string code;        // "OK", "PERMISSION_DENIED", ...
  std::string message;     // the refusal's or failure's message, at most 1 KB
};

struct AuditPage {
  std::vector<AuditRecord> records;  // oldest first
  int64_t first_kept = 0;            // the oldest sequence still kept (0: none yet)
  int64_t last = 0;                  // the newest sequence (0: none yet)
};

class AuditLog {
 public:
  explicit AuditLog(size_t capacity = 10000);

  // Stores the record (its sequence is assigned) and returns the sequence.
  int64_t Append(AuditRecord record);
  // Up to `max` records with sequence > after, oldest first.
  AuditPage After(int64_t after, size_t max) const;
  size_t capacity() const { return capacity_; }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::deque<AuditRecord> records_;
  int64_t next_ = 1;
};

}  // namespace terramesh::rover
