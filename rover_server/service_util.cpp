#include "rover_server/service_util.hpp"

namespace terramesh::rover {

v1::RoverState ToProto(RoverState state) {
  switch (state) {
    case RoverState::kIdle:
      return v1::ROVER_STATE_IDLE;
    case RoverState::kScanning:
      return v1::ROVER_STATE_SCANNING;
    case RoverState::kMapping:
      return v1::ROVER_STATE_MAPPING;
    case RoverState::kLocalizing:
      return v1::ROVER_STATE_LOCALIZING;
    case RoverState::kPlanning:
      return v1::ROVER_STATE_PLANNING;
    case RoverState::kAwaitingApproval:
      return v1::ROVER_STATE_AWAITING_APPROVAL;
    case RoverState::kDriving:
      return v1::ROVER_STATE_DRIVING;
    case RoverState::kEStopped:
      return v1::ROVER_STATE_E_STOPPED;
    case RoverState::kFault:
      return v1::ROVER_STATE_FAULT;
  }
  return v1::ROVER_STATE_UNSPECIFIED;
}

v1::RoverEvent ToProtoEvent(const RoverEventRecord& e) {
  v1::RoverEvent out;
  out.mutable_stamp()->set_unix_ns(ToUnixNanos(e.stamp));
  out.set_kind(e.kind);
  if (e.kind == "state") {
    out.set_from_state(ToProto(e.from));
    out.set_to_state(ToProto(e.to));
  }
  out.set_message(e.message);
  out.set_sequence(e.sequence);
  return out;
}

Lease FromProto(const v1::LeaseToken& token) { return Lease{token.lease_id(), token.epoch()}; }

void ToProto(const Lease& lease, v1::LeaseToken* out) {
  out->set_lease_id(lease.id);
  out->set_epoch(lease.epoch);
}

void ToProtoTime(double rover_t_s, v1::Timestamp* out) {
  out->set_unix_ns(ToUnixNanos(FromUnixNanos(0) + FromSeconds(rover_t_s)));
}

bool CallAlive(const grpc::ServerContext* context) {
  return !context->IsCancelled() && std::chrono::system_clock::now() < context->deadline();
}

grpc::Status ContextStatus(const grpc::ServerContext* context, const std::string& what) {
  if (std::chrono::system_clock::now() >= context->deadline()) {
    return {grpc::StatusCode::DEADLINE_EXCEEDED, what + ": the call's deadline passed"};
  }
  return {grpc::StatusCode::CANCELLED, what + ": cancelled by the client"};
}

}  // namespace terramesh::rover
