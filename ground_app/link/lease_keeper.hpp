// Holding the motion lease from the ground (docs/api.md, "Lease"): a keep-alive that renews it in
// the background, and a scoped lease for one-shot commands (taken, kept alive, returned).
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/core/error.hpp"
#include "ground_app/link/rover_link.hpp"

namespace terramesh::ground {

// Renews the lease in the background (the rover drops a lease that is not renewed within its
// timeout, and stops a segment whose holder went silent).
class LeaseKeepAlive {
 public:
  LeaseKeepAlive(RoverLink* link, LeaseToken lease, double period_s)
      : thread_([this, link, lease, period_s] {
          std::unique_lock<std::mutex> lock(mutex_);
          while (!stop_) {
            cv_.wait_for(lock, std::chrono::duration<double>(period_s));
            if (stop_) break;
            lock.unlock();
            auto r = link->RenewLease(lease);
            lock.lock();
            if (!r.ok() && r.error().code == ErrorCode::kFailedPrecondition) lost_ = true;
          }
        }) {}
  ~LeaseKeepAlive() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  bool lost() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lost_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool lost_ = false;
  std::thread thread_;  // last: starts after the members it uses
};

// 16 random hex digits: request ids of one-shot commands (a new command is a new request).
std::string RandomRequestSuffix();

// The lease for the length of a command: acquired with `request_id`, renewed in the background,
// returned when the object goes away.
class ScopedLease {
 public:
  static Result<std::unique_ptr<ScopedLease>> Acquire(RoverLink& link,
                                                      const std::string& request_id);
  ~ScopedLease();
  const LeaseToken& token() const { return lease_; }
  bool lost() { return keep_alive_->lost(); }

 private:
  ScopedLease(RoverLink& link, LeaseToken lease, std::string request_id);
  RoverLink& link_;
  LeaseToken lease_;
  std::string request_id_;
  std::unique_ptr<LeaseKeepAlive> keep_alive_;
};

}  // namespace terramesh::ground
