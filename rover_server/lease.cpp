#include "rover_server/lease.hpp"

#include <cmath>
#include <cstdio>
#include <random>

namespace terramesh::rover {
namespace {

std::string RandomId() {
  std::random_device device;
  std::string out;
  for (int i = 0; i < 4; ++i) {
    char buffer[9];
    std::snprintf(buffer, sizeof buffer, "%08x", static_cast<unsigned>(device()));
    out += buffer;
  }
  return out;
}

std::string Seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f s", s);
  return buffer;
}

}  // namespace

Status LeaseConfig::Validate() const {
  if (!std::isfinite(timeout_s) || timeout_s < 0.5 || timeout_s > 3600.0) {
    return InvalidArgument("lease.timeout_s: " + std::to_string(timeout_s) +
                           " (expected 0.5 to 3600 s)");
  }
  return Status::Ok();
}

LeaseManager::LeaseManager(const LeaseConfig& config, const WallClock& clock)
    : config_(config), clock_(clock) {
  TM_CHECK(config_.Validate().ok()) << config_.Validate().error().message;
}

Result<LeaseGrant> LeaseManager::Acquire(const std::string& holder, const std::string& request_id,
                                         bool break_existing) {
  if (holder.empty()) return InvalidArgument("holder: empty (name the client taking the lease)");
  std::lock_guard lock(mutex_);
  const Time now = clock_.Now();
  LeaseGrant grant;
  if (!returned_ && now < expires_) {
    if (holder == holder_ && !request_id.empty() && request_id == acquired_by_request_) {
      grant.lease = current_;
      grant.timeout_s = config_.timeout_s;
      grant.expires_in_s = ToSeconds(expires_ - now);
      grant.retry = true;
      return grant;
    }
    if (!break_existing) {
      return FailedPrecondition("the lease is held by " + holder_ + " (epoch " +
                                std::to_string(current_.epoch) + ") for " +
                                Seconds(ToSeconds(expires_ - now)) + " more");
    }
    grant.broken_holder = holder_;
  }
  current_.id = RandomId();
  ++current_.epoch;
  holder_ = holder;
  acquired_by_request_ = request_id;
  returned_ = false;
  expires_ = now + FromSeconds(config_.timeout_s);
  grant.lease = current_;
  grant.timeout_s = config_.timeout_s;
  grant.expires_in_s = config_.timeout_s;
  return grant;
}

Status LeaseManager::CheckLocked(const Lease& lease, Time now) const {
  if (lease.id.empty() && lease.epoch == 0) {
    return FailedPrecondition(
        "no lease given: AcquireLease first (only the lease holder may "
        "do this)");
  }
  if (current_.epoch == 0) return FailedPrecondition("no lease was ever granted");
  if (lease.epoch < current_.epoch) {
    return FailedPrecondition("stale lease: epoch " + std::to_string(lease.epoch) +
                              ", the current lease is epoch " + std::to_string(current_.epoch) +
                              " (held by " + holder_ + ")");
  }
  if (lease.epoch > current_.epoch || lease.id != current_.id) {
    return FailedPrecondition("unknown lease id for epoch " + std::to_string(lease.epoch));
  }
  if (returned_) {
    return FailedPrecondition("lease epoch " + std::to_string(lease.epoch) + " was returned");
  }
  if (now >= expires_) {
    return FailedPrecondition("lease epoch " + std::to_string(lease.epoch) + " expired " +
                              Seconds(ToSeconds(now - expires_)) + " ago (timeout " +
                              Seconds(config_.timeout_s) + " without RenewLease)");
  }
  return Status::Ok();
}

Result<LeaseGrant> LeaseManager::Renew(const Lease& lease) {
  std::lock_guard lock(mutex_);
  const Time now = clock_.Now();
  TM_RETURN_IF_ERROR(CheckLocked(lease, now));
  expires_ = now + FromSeconds(config_.timeout_s);
  return LeaseGrant{current_, config_.timeout_s, config_.timeout_s, false, {}};
}

Status LeaseManager::Return(const Lease& lease) {
  std::lock_guard lock(mutex_);
  TM_RETURN_IF_ERROR(CheckLocked(lease, clock_.Now()));
  returned_ = true;
  return Status::Ok();
}

Status LeaseManager::Check(const Lease& lease) const {
  std::lock_guard lock(mutex_);
  return CheckLocked(lease, clock_.Now());
}

bool LeaseManager::Held() const {
  std::lock_guard lock(mutex_);
  return !returned_ && clock_.Now() < expires_;
}

LeaseStatus LeaseManager::status() const {
  std::lock_guard lock(mutex_);
  const Time now = clock_.Now();
  LeaseStatus s;
  s.held = !returned_ && now < expires_;
  s.holder = holder_;
  s.epoch = current_.epoch;
  s.expires_in_s = s.held ? ToSeconds(expires_ - now) : 0.0;
  s.timeout_s = config_.timeout_s;
  return s;
}

}  // namespace terramesh::rover
