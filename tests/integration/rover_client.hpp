// A test client of the rover's API over real gRPC stubs (tests/integration): a lease with a
// keep-alive thread, the stop-scan-plan-go calls, and a telemetry recorder. Each call returns the
// grpc::Status so tests can check every refusal's code and message.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "terramesh/v1/guidance.grpc.pb.h"
#include "terramesh/v1/localization.grpc.pb.h"
#include "terramesh/v1/mapping.grpc.pb.h"
#include "terramesh/v1/planning.grpc.pb.h"
#include "terramesh/v1/rover.grpc.pb.h"

namespace terramesh::test {

class RoverClient {
 public:
  // Insecure unless credentials are given (mTLS: grpc::SslCredentials).
  explicit RoverClient(const std::string& address,
                       std::shared_ptr<grpc::ChannelCredentials> credentials = nullptr);
  ~RoverClient();

  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::Rover::Stub> rover;
  std::unique_ptr<v1::Mapping::Stub> mapping;
  std::unique_ptr<v1::Localization::Stub> localization;
  std::unique_ptr<v1::Planning::Stub> planning;
  std::unique_ptr<v1::Guidance::Stub> guidance;
  // The lease of the last successful AcquireLease: Scan, Mesh, Localize and Plan send it.
  v1::LeaseToken lease;
  // The progress stages of the last Mesh() call, in the order they arrived.
  std::vector<std::string> mesh_stages;

  grpc::Status AcquireLease(const std::string& holder, v1::LeaseToken* lease);
  // Renews `lease` every period_s on a thread until StopKeepAlive (or destruction).
  void StartKeepAlive(const v1::LeaseToken& lease, double period_s);
  void StopKeepAlive();

  grpc::Status Scan(int64_t* scan_id);
  grpc::Status Mesh(int64_t scan_id, v1::MeshBuilt* built = nullptr);
  grpc::Status Localize(int64_t scan_id, v1::LocalizeResponse* response);
  grpc::Status Plan(double x, double y, const std::string& cost, v1::Plan* plan,
                    double deadline_s = 120.0, double segment_min_m = 0.0,
                    double segment_max_m = 0.0);
  grpc::Status Approve(const v1::LeaseToken& lease, const v1::Plan& plan, int32_t index,
                       double valid_for_s = 600.0, uint64_t hash_xor = 0);
  // Executes and reads the stream to its end; the progress messages and the done message.
  grpc::Status Execute(const v1::LeaseToken& lease, const v1::Plan& plan, int32_t index,
                       v1::ExecutionDone* done, std::vector<v1::ExecutionProgress>* progress,
                       uint64_t hash_xor = 0, double deadline_s = 600.0,
                       bool survey_at_end = false);
  grpc::Status Status(v1::RoverStatus* status);

  std::atomic<int64_t> renewals{0};
  std::atomic<int64_t> renewal_failures{0};

 private:
  std::atomic<bool> keep_alive_{false};
  std::thread keep_alive_thread_;
};

// Records a StreamTelemetry stream on its own channel and thread.
class TelemetryRecorder {
 public:
  TelemetryRecorder(const std::string& address, double rate_hz, int32_t depth = 0,
                    std::shared_ptr<grpc::ChannelCredentials> credentials = nullptr);
  ~TelemetryRecorder();  // cancels and joins
  void Stop();
  std::vector<v1::Telemetry> samples() const;
  grpc::Status status() const;

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Rover::Stub> stub_;
  grpc::ClientContext context_;
  mutable std::mutex mutex_;
  std::vector<v1::Telemetry> samples_;
  grpc::Status status_;
  std::thread thread_;
};

std::chrono::system_clock::time_point DeadlineIn(double seconds);

}  // namespace terramesh::test
