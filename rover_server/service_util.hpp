// Shared by the gRPC handlers (docs/api.md): state and lease conversions, deadline and
// cancellation checks. Handlers stay thin: admit (call_gate.hpp), convert, call the Rover,
// convert back.
#pragma once

#include <chrono>
#include <string>

#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include "proto/convert/status_convert.hpp"
#include "rover_server/lease.hpp"
#include "rover_server/rover.hpp"
#include "rover_server/state_machine.hpp"
#include "terramesh/v1/common.pb.h"

namespace terramesh::rover {

v1::RoverState ToProto(RoverState state);
v1::RoverEvent ToProtoEvent(const RoverEventRecord& event);
Lease FromProto(const v1::LeaseToken& token);
void ToProto(const Lease& lease, v1::LeaseToken* out);
void ToProtoTime(double rover_t_s, v1::Timestamp* out);

// True while the call may go on: not cancelled, deadline not passed.
bool CallAlive(const grpc::ServerContext* context);
// The status for a call that stopped because of its context.
grpc::Status ContextStatus(const grpc::ServerContext* context, const std::string& what);

}  // namespace terramesh::rover
