// terramesh.v1.Mapping over the Rover core (docs/api.md). Handlers convert, call the core and
// convert back (STYLE.md habit 2). Synchronous gRPC API: each call runs on a thread of the
// server's pool; the long AcquireScan checks cancellation and its deadline once per progress
// callback (at least once per scanned row).
#pragma once

#include "rover_server/call_gate.hpp"
#include "rover_server/rover.hpp"
#include "terramesh/v1/mapping.grpc.pb.h"

namespace terramesh::rover {

class MappingService final : public v1::Mapping::Service {
 public:
  explicit MappingService(CallGate& gate) : gate_(gate), rover_(gate.rover()) {}

  grpc::Status AcquireScan(grpc::ServerContext* context, const v1::AcquireScanRequest* request,
                           grpc::ServerWriter<v1::AcquireScanResponse>* writer) override;
  grpc::Status GetScan(grpc::ServerContext* context, const v1::GetScanRequest* request,
                       grpc::ServerWriter<v1::ScanChunk>* writer) override;
  grpc::Status ListScans(grpc::ServerContext* context, const v1::ListScansRequest* request,
                         v1::ListScansResponse* response) override;
  grpc::Status BuildMesh(grpc::ServerContext* context, const v1::BuildMeshRequest* request,
                         grpc::ServerWriter<v1::BuildMeshResponse>* writer) override;
  grpc::Status GetMesh(grpc::ServerContext* context, const v1::GetMeshRequest* request,
                       grpc::ServerWriter<v1::MeshChunk>* writer) override;
  grpc::Status GetMap(grpc::ServerContext* context, const v1::GetMapRequest* request,
                      v1::MapInfo* response) override;

 private:
  grpc::Status RunAcquireScan(const Call& call, grpc::ServerContext* context,
                              const v1::AcquireScanRequest* request,
                              grpc::ServerWriter<v1::AcquireScanResponse>* writer);
  grpc::Status RunBuildMesh(const Call& call, grpc::ServerContext* context,
                            const v1::BuildMeshRequest* request,
                            grpc::ServerWriter<v1::BuildMeshResponse>* writer);

  CallGate& gate_;
  Rover& rover_;
};

}  // namespace terramesh::rover
