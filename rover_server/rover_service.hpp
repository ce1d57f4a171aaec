// terramesh.v1.Rover over the Rover core (docs/api.md): status, telemetry fan-out, E-stop,
// lease. Handlers convert and call the core.
#pragma once

#include "rover_server/call_gate.hpp"
#include "rover_server/rover.hpp"
#include "terramesh/v1/rover.grpc.pb.h"

namespace terramesh::rover {

class RoverService final : public v1::Rover::Service {
 public:
  explicit RoverService(CallGate& gate) : gate_(gate), rover_(gate.rover()) {}

  grpc::Status GetStatus(grpc::ServerContext* context, const v1::GetStatusRequest* request,
                         v1::RoverStatus* response) override;
  grpc::Status StreamTelemetry(grpc::ServerContext* context,
                               const v1::StreamTelemetryRequest* request,
                               grpc::ServerWriter<v1::Telemetry>* writer) override;
  grpc::Status EmergencyStop(grpc::ServerContext* context, const v1::EmergencyStopRequest* request,
                             v1::EmergencyStopResponse* response) override;
  grpc::Status ClearEmergencyStop(grpc::ServerContext* context,
                                  const v1::ClearEmergencyStopRequest* request,
                                  v1::ClearEmergencyStopResponse* response) override;
  grpc::Status AcquireLease(grpc::ServerContext* context, const v1::AcquireLeaseRequest* request,
                            v1::LeaseResponse* response) override;
  grpc::Status RenewLease(grpc::ServerContext* context, const v1::RenewLeaseRequest* request,
                          v1::LeaseResponse* response) override;
  grpc::Status ReturnLease(grpc::ServerContext* context, const v1::ReturnLeaseRequest* request,
                           v1::ReturnLeaseResponse* response) override;
  grpc::Status ListAudit(grpc::ServerContext* context, const v1::ListAuditRequest* request,
                         v1::ListAuditResponse* response) override;

 private:
  CallGate& gate_;
  Rover& rover_;
};

// The telemetry message of a sample.
void ToProto(const TelemetrySample& sample, v1::Telemetry* out);

}  // namespace terramesh::rover
