#include "rover_server/call_gate.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>

#include "common/core/text.hpp"

namespace terramesh::rover {
namespace {

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "UNKNOWN";
  }
}

int64_t UnixNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Deterministic bytes of the request without its request id.
std::string Digest(const google::protobuf::Message& request) {
  std::unique_ptr<google::protobuf::Message> copy(request.New());
  copy->CopyFrom(request);
  if (const auto* field = copy->GetDescriptor()->FindFieldByName("request_id");
      field != nullptr && field->type() == google::protobuf::FieldDescriptor::TYPE_STRING) {
    copy->GetReflection()->ClearField(copy.get(), field);
  }
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream out(&stream);
    out.SetSerializationDeterministic(true);
    copy->SerializeToCodedStream(&out);
  }
  return Sha256Hex(bytes);
}

std::string Bounded(const std::string& text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  size_t cut = max_bytes;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " bytes)";
}

}  // namespace

std::string Call::short_method() const {
  const std::string_view m = policy->method;
  return std::string(m.substr(m.rfind('.') + 1));
}

RequestKey KeyOf(const Call& call, const std::string& scope) {
  return RequestKey{call.principal.name + (scope.empty() ? "" : "/" + scope), call.short_method(),
                    call.request_id, call.digest};
}

std::string LeaseScope(uint64_t epoch) { return "lease " + std::to_string(epoch); }

Result<Call> CallGate::Admit(const grpc::ServerContext& context, std::string_view method,
                             const google::protobuf::Message& request,
                             const std::string& request_id) {
  const MethodPolicy& policy = PolicyFor(method);
  auto who = auth_.Authenticate(context);
  if (!who.ok()) {
    const grpc::Status refused = proto::ToGrpcStatus(who.error());
    AuditRefusal(context, method, nullptr, request_id, "", refused);
    return who.error();
  }
  if (!api::Allows(who->role, policy.role)) {
    const Error denied =
        PermissionDenied(std::string(method.substr(method.rfind('.') + 1)) + " needs the role " +
                         std::string(api::RoleName(policy.role)) + "; " + who->name + " is " +
                         std::string(api::RoleName(who->role)));
    AuditRefusal(context, method, &*who, request_id, "", proto::ToGrpcStatus(denied));
    return denied;
  }
  Call call;
  call.policy = &policy;
  call.principal = std::move(who).value();
  call.peer = context.peer();
  if (policy.kind == CallKind::kMutation) {
    if (Status s = CheckText("request_id", request_id, kRequestIdLimit); !s.ok()) {
      call.request_id = Quote(request_id, kRequestIdLimit.max_bytes);
      Record(call, proto::ToGrpcStatus(s.error()));
      return s.error();
    }
    call.request_id = request_id;
    call.digest = Digest(request);
  }
  rover_.NoteClientActivity();  // authenticated callers keep the link alive, nobody else
  return call;
}

void CallGate::Record(const Call& call, const grpc::Status& status) {
  if (call.policy->kind == CallKind::kRead) return;
  if (call.policy->kind == CallKind::kKeepAlive && status.ok()) return;
  AuditRecord r;
  r.rover_t_s = rover_.Now();
  r.unix_ns = UnixNs();
  r.principal = call.principal.name;
  r.role = call.principal.role;
  r.authenticated = true;
  r.method = call.principal.method;
  r.peer = Bounded(call.peer, 128);
  r.rpc = std::string(call.policy->method);
  r.request_id = call.request_id;
  r.digest = call.digest;
  r.code = CodeName(status.error_code());
  r.message = Bounded(status.error_message(), kReasonLimit.max_bytes);
  const int64_t seq = audit().Append(r);
  spdlog::info("audit {}: {} ({}, {}) {} id={} -> {}{}{}", seq, EscapeControl(r.principal),
               api::RoleName(r.role), api::AuthMethodName(r.method), r.rpc, Quote(r.request_id, 40),
               r.code, status.ok() ? "" : ": ", EscapeControl(Bounded(r.message, 200)));
}

void CallGate::AuditRefusal(const grpc::ServerContext& context, std::string_view method,
                            const api::Principal* who, const std::string& request_id,
                            const std::string& digest, const grpc::Status& status) {
  AuditRecord r;
  r.rover_t_s = rover_.Now();
  r.unix_ns = UnixNs();
  if (who != nullptr) {
    r.principal = who->name;
    r.role = who->role;
    r.method = who->method;
    r.authenticated = true;
  }
  r.peer = Bounded(context.peer(), 128);
  r.rpc = std::string(method);
  // A refused id may be anything: keep a bounded, printable quote of it.
  r.request_id = CheckText("request_id", request_id, kRequestIdLimit).ok()
                     ? request_id
                     : Quote(request_id, kRequestIdLimit.max_bytes);
  r.digest = digest;
  r.code = CodeName(status.error_code());
  r.message = Bounded(status.error_message(), kReasonLimit.max_bytes);
  const int64_t seq = audit().Append(r);
  spdlog::warn("audit {}: refused {} from {} ({}): {}: {}", seq, r.rpc, r.peer,
               who ? EscapeControl(who->name) : std::string("unauthenticated"), r.code,
               EscapeControl(Bounded(r.message, 200)));
}

}  // namespace terramesh::rover
