// The one door every RPC passes (docs/api.md, "Trust model"): authenticate the caller, check its
// role against the access table, bound the request id, digest the request, run a mutation once
// per (caller, request id), and audit. Handlers call Admit first and Record (or Once, which
// records) last; everything between is convert, call the rover, convert back.
#pragma once

#include <string>
#include <string_view>

#include <google/protobuf/message.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include "common/api/identity.hpp"
#include "proto/convert/status_convert.hpp"
#include "rover_server/access_policy.hpp"
#include "rover_server/audit_log.hpp"
#include "rover_server/auth.hpp"
#include "rover_server/request_log.hpp"
#include "rover_server/rover.hpp"

namespace terramesh::rover {

// An admitted call: who makes it and what it asks.
struct Call {
  const MethodPolicy* policy = nullptr;
  api::Principal principal;
  std::string peer;
  std::string request_id;
  std::string digest;  // SHA-256 of the request with its request_id cleared (mutations)
  std::string short_method() const;  // "PlanPath"
};

class CallGate {
 public:
  CallGate(Rover& rover, Authenticator& auth) : rover_(rover), auth_(auth) {}

  // Admits the call or returns the refusal (UNAUTHENTICATED, PERMISSION_DENIED, or
  // INVALID_ARGUMENT for a request id out of bounds), already audited. `request_id` is the
  // request's id field ("" for requests without one).
  Result<Call> Admit(const grpc::ServerContext& context, std::string_view method,
                     const google::protobuf::Message& request, const std::string& request_id);

  // Audits the call's outcome as its policy says (mutations always, keep-alives when refused).
  void Record(const Call& call, const grpc::Status& status);

  // Runs a unary mutation once per (caller + scope, method, request id, digest), records its
  // outcome and audits it. `scope` narrows the caller's namespace ("lease 3": an id may be used
  // again under the next lease). Only successes are kept for replay: a refusal or failure never
  // replays, so a corrected retry runs.
  template <class Response, class Run>
  grpc::Status Once(const Call& call, const std::string& scope, Response* response, Run&& run);

  Rover& rover() { return rover_; }
  bool secure() const { return auth_.secure(); }
  AuditLog& audit() { return rover_.audit(); }

 private:
  void AuditRefusal(const grpc::ServerContext& context, std::string_view method,
                    const api::Principal* who, const std::string& request_id,
                    const std::string& digest, const grpc::Status& status);

  Rover& rover_;
  Authenticator& auth_;
};

// The key of a call in the rover's request log.
RequestKey KeyOf(const Call& call, const std::string& scope);

template <class Response, class Run>
grpc::Status CallGate::Once(const Call& call, const std::string& scope, Response* response,
                            Run&& run) {
  auto ticket = rover_.requests().Begin(KeyOf(call, scope));
  if (!ticket.ok()) {
    const grpc::Status refused = proto::ToGrpcStatus(ticket.error());
    Record(call, refused);
    return refused;
  }
  if (const auto& replay = ticket->replay()) {
    response->ParseFromString(replay->response);
    Record(call, grpc::Status::OK);
    return grpc::Status::OK;
  }
  const grpc::Status status = run();
  if (status.ok()) ticket->Finish(RecordedOutcome::Success(response->SerializeAsString()));
  Record(call, status);
  return status;
}

// "lease 3": the scope of a call made on a lease.
std::string LeaseScope(uint64_t epoch);

}  // namespace terramesh::rover
