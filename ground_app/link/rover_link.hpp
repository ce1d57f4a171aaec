// The ground's connection to a rover, as a narrow interface (STYLE.md habit 3): the gRPC
// implementation here (ConnectGrpc), an in-process fake for the mission runner's unit tests
// (tests/ground_app). No gRPC in this header. Calls block; the console calls them off
// its UI thread. Calls may be made from several threads at once (a lease keep-alive beside the
// runner). Every mutating call takes a request id: a retry with the same id runs once on the
// rover (docs/api.md), which is how a mission survives a lost link without doing anything twice.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/scan_stats.hpp"
#include "ground_app/model/rover_reports.hpp"

namespace terramesh::ground {

// Telemetry arriving in the background (Rover.StreamTelemetry): Drain() hands over what arrived
// since the last call. The stream is cancelled when the object is destroyed.
class TelemetryStream {
 public:
  virtual ~TelemetryStream() = default;
  virtual std::vector<TelemetryReport> Drain() = 0;
  // Ok while the stream runs; the error that ended it otherwise (a lost link).
  virtual Status status() const = 0;
};

class RoverLink {
 public:
  virtual ~RoverLink() = default;
  virtual const std::string& address() const = 0;
  // Waits until the rover answers (after a lost link or a server restart); Unavailable if not
  // within timeout_s.
  virtual Status WaitForConnection(double timeout_s) = 0;

  // --- Mapping --------------------------------------------------------------------------------
  // Takes a scan; on_progress is called for each progress event, returning false cancels the
  // scan (FailedPrecondition "cancelled"). noise_seed 0 lets the rover choose.
  virtual Result<AcquireReport> AcquireScan(
      const LeaseToken& lease, uint64_t noise_seed,
      const std::function<bool(const ProgressEvent&)>& on_progress,
      const std::string& request_id = "") = 0;
  // Fetches a kept scan in chunks and verifies the point count and CRC-32 (DataLoss if not).
  virtual Result<FetchedScan> GetScan(int64_t scan_id, int32_t max_points_per_chunk = 0) = 0;
  virtual Result<std::vector<ScanStats>> ListScans() = 0;
  virtual Result<MeshBuildReport> BuildMesh(
      const std::string& request_id, const LeaseToken& lease, int64_t scan_id,
      const std::function<void(const ProgressEvent&)>& on_progress) = 0;
  // A scan's mesh (scan_id > 0) or the planner's composite map (scan_id 0), CRC-32 checked.
  virtual Result<FetchedMesh> GetMesh(int64_t scan_id) = 0;
  virtual Result<MapReport> GetMap() = 0;

  // --- Localization ---------------------------------------------------------------------------
  virtual Result<LocalizeReport> Localize(const std::string& request_id, const LeaseToken& lease,
                                          int64_t scan_id) = 0;

  // --- Planning -------------------------------------------------------------------------------
  virtual Result<std::vector<CostFunctionInfo>> ListCostFunctions() = 0;
  virtual Result<PlanReport> PlanPath(const PlanRequest& request) = 0;

  // A kept plan (plan_id 0: the current one), as the rover has it now.
  virtual Result<PlanReport> GetPlan(int64_t plan_id) = 0;

  // --- Guidance (lease holder only) -------------------------------------------------------
  // The approver is the link's own identity (the rover never takes a name from a request).
  virtual Result<ApprovalReport> ApproveSegment(const std::string& request_id,
                                                const LeaseToken& lease, int64_t plan_id,
                                                int32_t segment_index, uint64_t segment_hash,
                                                double valid_for_s) = 0;
  virtual Result<ApprovalReport> RejectSegment(const std::string& request_id,
                                               const LeaseToken& lease, int64_t plan_id,
                                               int32_t segment_index,
                                               const std::string& reason) = 0;
  // Drives an approved segment to its end or until it stops; on_progress sees each progress
  // message (returning false cancels the call, which stops the rover). The report says how driving
  // ended; an early stop is a report (outcome != "reached"), not an error. Errors: the refusals
  // (FailedPrecondition naming which) and a lost link.
  virtual Result<ExecutionReport> ExecuteSegment(
      const std::string& request_id, const LeaseToken& lease, int64_t plan_id,
      int32_t segment_index, uint64_t segment_hash,
      const std::function<bool(const ExecutionProgressReport&)>& on_progress) = 0;

  // --- Rover ----------------------------------------------------------------------------------
  virtual Result<RoverStatusReport> GetStatus() = 0;
  // The lease is granted to the link's identity.
  virtual Result<LeaseToken> AcquireLease(const std::string& request_id) = 0;
  virtual Result<LeaseToken> RenewLease(const LeaseToken& lease) = 0;
  virtual Status ReturnLease(const std::string& request_id, const LeaseToken& lease) = 0;
  virtual Status EmergencyStop(const std::string& request_id, const std::string& reason) = 0;
  // Clears a latched E-stop (lease holder only): FailedPrecondition naming why otherwise.
  virtual Status ClearEmergencyStop(const std::string& request_id, const LeaseToken& lease) = 0;
  // The stream's first sample is the rover now (it has arrived when this returns). lossless: on
  // the rover's lockstep clock, the rover waits for this reader rather than drop a sample.
  virtual Result<std::unique_ptr<TelemetryStream>> StreamTelemetry(double rate_hz,
                                                                   bool lossless) = 0;
  // The rover's audit records after `after_sequence` (at most max_records, <= 1000).
  virtual Result<AuditPageReport> ListAudit(int64_t after_sequence, int32_t max_records) = 0;
};

// Who the ground station is to the rover (docs/api.md, "Trust model"): a client certificate
// signed by the team CA (mTLS), a bearer token, or nothing (a rover serving without TLS).
struct LinkCredentials {
  // A folder written by `ground_app certs init`: ca.pem and IDENTITY.pem / IDENTITY.key.
  std::string tls_dir;
  std::string identity;
  // Explicit files (override the folder's).
  std::string ca_file, cert_file, key_file;
  // A bearer token (sent as "authorization: Bearer TOKEN"); with TLS only the CA is needed.
  std::string token;
  // The name to check in the rover's certificate (default: the address's host).
  std::string server_name;

  bool tls() const { return !tls_dir.empty() || !ca_file.empty(); }
  std::string ca() const;
  std::string cert() const;
  std::string key() const;
  // "certificate operator-1 (tls dir out/certs)", "token", "insecure"
  std::string Describe() const;
};

// Reads the TERRAMESH_TLS_DIR, TERRAMESH_IDENTITY and TERRAMESH_TOKEN_FILE environment
// variables into the fields that are still empty.
void CredentialsFromEnvironment(LinkCredentials& credentials);

struct GrpcLinkOptions {
  double connect_timeout_s = 5.0;  // to establish the channel
  double call_timeout_s = 300.0;   // deadline of each call
  // The channel retries a lost connection at least this often (gRPC's backoff would otherwise
  // grow to minutes while a server restarts).
  double max_reconnect_backoff_s = 1.0;
  LinkCredentials credentials;
};

// Connects to a rover server at HOST:PORT. Unavailable when it does not answer in time.
Result<std::unique_ptr<RoverLink>> ConnectGrpc(const std::string& address,
                                               const GrpcLinkOptions& options = {});

}  // namespace terramesh::ground
