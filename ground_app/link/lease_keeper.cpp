#include "ground_app/link/lease_keeper.hpp"

#include <algorithm>
#include <cstdio>
#include <random>

namespace terramesh::ground {

std::string RandomRequestSuffix() {
  std::random_device device;
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%08x%08x", static_cast<unsigned>(device()),
                static_cast<unsigned>(device()));
  return buffer;
}

Result<std::unique_ptr<ScopedLease>> ScopedLease::Acquire(RoverLink& link,
                                                          const std::string& request_id) {
  auto lease = link.AcquireLease(request_id);
  if (!lease.ok()) return lease.error();
  return std::unique_ptr<ScopedLease>(new ScopedLease(link, *lease, request_id));
}

ScopedLease::ScopedLease(RoverLink& link, LeaseToken lease, std::string request_id)
    : link_(link), lease_(std::move(lease)), request_id_(std::move(request_id)) {
  const double period = std::clamp(lease_.timeout_s / 4.0, 0.05, 1.0);
  keep_alive_ = std::make_unique<LeaseKeepAlive>(&link_, lease_, period);
}

ScopedLease::~ScopedLease() {
  keep_alive_.reset();
  (void)link_.ReturnLease(request_id_ + ".return", lease_);  // it times out on its own otherwise
}

}  // namespace terramesh::ground
