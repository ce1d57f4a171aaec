#include "rover_server/service/rover_service.hpp"

#include <climits>
#include <cmath>

#include "common/core/text.hpp"
#include "proto/convert/convert.hpp"
#include "proto/convert/status_convert.hpp"
#include "rover_server/service/service_util.hpp"

namespace terramesh::rover {
namespace {

v1::DriverHealth::Status ToProto(DriverStatus s) {
  switch (s) {
    case DriverStatus::kOk:
      return v1::DriverHealth::STATUS_OK;
    case DriverStatus::kStarting:
      return v1::DriverHealth::STATUS_STARTING;
    case DriverStatus::kTimeout:
      return v1::DriverHealth::STATUS_TIMEOUT;
    case DriverStatus::kError:
      return v1::DriverHealth::STATUS_ERROR;
    case DriverStatus::kClosed:
      return v1::DriverHealth::STATUS_CLOSED;
  }
  return v1::DriverHealth::STATUS_UNSPECIFIED;
}

void ToProto(const localization::LocalizationHealth& h, v1::LocalizationHealth* out) {
  out->set_ok(h.ok);
  out->set_reason(h.reason);
  out->set_distance_since_fix_m(h.distance_since_fix_m);
  out->set_fix_position_sigma_m(h.fix_position_sigma_m);
  out->set_fix_yaw_sigma_rad(h.fix_yaw_sigma_rad);
  for (const std::string& a : h.free_axes) out->add_free_axes(a);
  out->set_max_distance_since_fix_m(h.policy.max_distance_since_fix_m);
  out->set_max_position_sigma_m(h.policy.max_position_sigma_m);
  out->set_max_yaw_sigma_rad(h.policy.max_yaw_sigma_rad);
}

void FillGrant(const LeaseGrant& g, v1::LeaseResponse* out) {
  ToProto(g.lease, out->mutable_lease());
  out->set_timeout_s(g.timeout_s);
  out->set_expires_in_s(g.expires_in_s);
}

}  // namespace

void ToProto(const TelemetrySample& s, v1::Telemetry* out) {
  out->set_sequence(s.sequence);
  out->mutable_stamp()->set_unix_ns(ToUnixNanos(s.stamp));
  out->set_wall_unix_ns(ToUnixNanos(s.wall));
  out->set_state(ToProto(s.state));
  proto::ToProto(s.T_map_base_estimated, out->mutable_t_map_base_estimated());
  proto::ToProto(s.covariance, out->mutable_covariance());
  out->set_has_true_pose(s.T_map_base_true.has_value());
  if (s.T_map_base_true) proto::ToProto(*s.T_map_base_true, out->mutable_t_map_base_true());
  out->set_roll_rad(s.roll_rad);
  out->set_pitch_rad(s.pitch_rad);
  out->set_yaw_rad(s.yaw_rad);
  out->set_v_commanded_mps(s.v_commanded_mps);
  out->set_omega_commanded_radps(s.omega_commanded_radps);
  out->set_v_measured_mps(s.v_measured_mps);
  out->set_omega_measured_radps(s.omega_measured_radps);
  out->set_cross_track_m(s.cross_track_m);
  out->set_progress_m(s.progress_m);
  out->set_segment_length_m(s.segment_length_m);
  out->set_rho_m(s.rho_m);
  out->set_alpha_rad(s.alpha_rad);
  out->set_beta_rad(s.beta_rad);
  out->set_plan_id(s.plan_id);
  out->set_segment_index(s.segment_index);
  for (const RoverEventRecord& e : s.events) *out->add_events() = ToProtoEvent(e);
  out->set_dropped(s.dropped);
  out->set_estop_latched(s.estop_latched);
  ToProto(s.localization_health, out->mutable_localization_health());
}

namespace {

v1::Role ToProto(api::Role r) {
  switch (r) {
    case api::Role::kObserver:
      return v1::ROLE_OBSERVER;
    case api::Role::kOperator:
      return v1::ROLE_OPERATOR;
    case api::Role::kSupervisor:
      return v1::ROLE_SUPERVISOR;
  }
  return v1::ROLE_UNSPECIFIED;
}

v1::AuthMethod ToProto(api::AuthMethod m) {
  switch (m) {
    case api::AuthMethod::kCertificate:
      return v1::AUTH_METHOD_CERTIFICATE;
    case api::AuthMethod::kToken:
      return v1::AUTH_METHOD_TOKEN;
    case api::AuthMethod::kInsecure:
      return v1::AUTH_METHOD_INSECURE;
  }
  return v1::AUTH_METHOD_UNSPECIFIED;
}

void ToProto(const api::Principal& p, v1::Principal* out) {
  out->set_name(p.name);
  out->set_role(ToProto(p.role));
  out->set_auth_method(ToProto(p.method));
}

constexpr const char* kGetStatus = "terramesh.v1.Rover.GetStatus";
constexpr const char* kStreamTelemetry = "terramesh.v1.Rover.StreamTelemetry";
constexpr const char* kEmergencyStop = "terramesh.v1.Rover.EmergencyStop";
constexpr const char* kClearEmergencyStop = "terramesh.v1.Rover.ClearEmergencyStop";
constexpr const char* kAcquireLease = "terramesh.v1.Rover.AcquireLease";
constexpr const char* kRenewLease = "terramesh.v1.Rover.RenewLease";
constexpr const char* kReturnLease = "terramesh.v1.Rover.ReturnLease";
constexpr const char* kListAudit = "terramesh.v1.Rover.ListAudit";

}  // namespace

grpc::Status RoverService::GetStatus(grpc::ServerContext* context,
                                     const v1::GetStatusRequest* request,
                                     v1::RoverStatus* response) {
  auto call = gate_.Admit(*context, kGetStatus, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  const RoverStatusReport s = rover_.GetStatus();
  response->set_state(ToProto(s.state));
  response->set_state_reason(s.state_reason);
  ToProtoTime(s.t_s, response->mutable_stamp());
  auto* e = response->mutable_estop();
  e->set_latched(s.estop_latched);
  e->set_by(s.estop_by);
  e->set_reason(s.estop_reason);
  ToProtoTime(s.estop_t_s, e->mutable_stamp());
  auto* l = response->mutable_lease();
  l->set_held(s.lease.held);
  l->set_holder(s.lease.holder);
  l->set_epoch(s.lease.epoch);
  l->set_expires_in_s(s.lease.expires_in_s);
  l->set_timeout_s(s.lease.timeout_s);
  proto::ToProto(s.pose.T_map_base, response->mutable_t_map_base_estimated());
  proto::ToProto(s.pose.covariance, response->mutable_covariance());
  response->set_has_true_pose(s.pose.T_map_base_true.has_value());
  if (s.pose.T_map_base_true) {
    proto::ToProto(*s.pose.T_map_base_true, response->mutable_t_map_base_true());
  }
  response->set_lost(s.pose.lost);
  response->set_map_version(s.map_version);
  response->set_current_plan_id(s.current_plan_id);
  response->set_executing_segment(s.executing_segment);
  for (const DriverHealth& h : s.drivers) {
    auto* d = response->add_drivers();
    d->set_name(h.name);
    d->set_status(ToProto(h.status));
    d->set_device(h.device);
    d->set_age_s(h.age_s);
    d->set_timeout_s(h.timeout_s);
    d->set_good_frames(h.good_frames);
    d->set_bad_frames(h.bad_frames);
    d->set_message(h.message);
  }
  response->set_fault(s.fault);
  response->set_scans(s.scans);
  response->set_time_scale(s.time_scale);
  response->set_control_period_s(s.control_period_s);
  response->set_odometer_m(s.odometer_m);
  ToProto(call->principal, response->mutable_caller());
  response->set_transport_secure(gate_.secure());
  response->set_estop_count(rover_.estop_count());
  response->set_audit_last_sequence(rover_.audit().After(INT64_MAX, 0).last);
  response->set_clock(rover_.lockstep() ? v1::ROVER_CLOCK_LOCKSTEP : v1::ROVER_CLOCK_WALL);
  ToProto(s.localization_health, response->mutable_localization_health());
  return grpc::Status::OK;
}

grpc::Status RoverService::StreamTelemetry(grpc::ServerContext* context,
                                           const v1::StreamTelemetryRequest* request,
                                           grpc::ServerWriter<v1::Telemetry>* writer) {
  auto call = gate_.Admit(*context, kStreamTelemetry, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  const double rate = request->rate_hz() == 0.0 ? 10.0 : request->rate_hz();
  if (!std::isfinite(rate) || rate <= 0.0 || rate > TelemetryHub::kMaxRateHz) {
    return {grpc::StatusCode::INVALID_ARGUMENT, "rate_hz: " + std::to_string(request->rate_hz()) +
                                                    " (expected 0 for 10 Hz, or up to " + "50 Hz)"};
  }
  const int32_t depth = request->queue_depth() == 0 ? 16 : request->queue_depth();
  if (depth < 1 || depth > 1024) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "queue_depth: " + std::to_string(request->queue_depth()) +
                " (expected 0 for 16, or 1..1024)"};
  }
  auto subscription =
      rover_.SubscribeTelemetry(rate, static_cast<size_t>(depth), request->lossless());
  if (!subscription.ok()) return proto::ToGrpcStatus(subscription.error());
  v1::Telemetry message;
  while (CallAlive(context)) {
    auto sample = (*subscription)->Pop(std::chrono::milliseconds(100));
    if (!sample) continue;
    message.Clear();
    ToProto(*sample, &message);
    if (!writer->Write(message)) break;  // the client went away
  }
  return CallAlive(context) ? grpc::Status::OK : ContextStatus(context, "StreamTelemetry");
}

grpc::Status RoverService::EmergencyStop(grpc::ServerContext* context,
                                         const v1::EmergencyStopRequest* request,
                                         v1::EmergencyStopResponse* response) {
  // Not deduplicated by request_id (pressing it again is harmless and must never be delayed),
  // and never refused for its text: a reason out of bounds is stored cut and escaped.
  auto call = gate_.Admit(*context, kEmergencyStop, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  std::string reason = request->reason();
  if (!CheckText("reason", reason, kReasonLimit).ok()) {
    reason = EscapeControl(reason.substr(0, kReasonLimit.max_bytes / 4)) +
             " (reason cut: " + std::to_string(request->reason().size()) + " bytes)";
  }
  const EStopReport r = rover_.EmergencyStop(call->principal.name, reason);
  auto* e = response->mutable_estop();
  e->set_latched(true);
  e->set_by(r.by);
  e->set_reason(r.reason);
  ToProtoTime(r.t_s, e->mutable_stamp());
  response->set_applied_after_s(r.applied_after_s);
  response->set_control_period_s(r.control_period_s);
  response->set_v_commanded_mps(r.v_commanded_mps);
  response->set_was_driving(r.was_driving);
  gate_.Record(*call, grpc::Status::OK);
  return grpc::Status::OK;
}

grpc::Status RoverService::ClearEmergencyStop(grpc::ServerContext* context,
                                              const v1::ClearEmergencyStopRequest* request,
                                              v1::ClearEmergencyStopResponse* response) {
  auto call = gate_.Admit(*context, kClearEmergencyStop, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  // A new stop is a new thing to clear: an id reused after the next E-stop runs again.
  const std::string scope =
      LeaseScope(request->lease().epoch()) + "/estop " + std::to_string(rover_.estop_count());
  return gate_.Once(*call, scope, response, [&] {
    if (Status s = rover_.ClearEmergencyStop(FromProto(request->lease()), call->principal);
        !s.ok()) {
      return proto::ToGrpcStatus(s.error());
    }
    response->set_state(ToProto(rover_.GetStatus().state));
    return grpc::Status::OK;
  });
}

grpc::Status RoverService::AcquireLease(grpc::ServerContext* context,
                                        const v1::AcquireLeaseRequest* request,
                                        v1::LeaseResponse* response) {
  auto call = gate_.Admit(*context, kAcquireLease, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  // Not replayed from the request log: a lease token is handed out by the lease manager alone,
  // and only to its holder (the holder's retry with the same id gets its lease again).
  auto g = rover_.AcquireLease(call->principal, request->request_id(), request->break_existing());
  if (!g.ok()) {
    const grpc::Status refused = proto::ToGrpcStatus(g.error());
    gate_.Record(*call, refused);
    return refused;
  }
  FillGrant(*g, response);
  response->set_holder(call->principal.name);
  gate_.Record(*call, grpc::Status::OK);
  return grpc::Status::OK;
}

grpc::Status RoverService::RenewLease(grpc::ServerContext* context,
                                      const v1::RenewLeaseRequest* request,
                                      v1::LeaseResponse* response) {
  auto call = gate_.Admit(*context, kRenewLease, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  auto g = rover_.RenewLease(FromProto(request->lease()));
  if (!g.ok()) {
    const grpc::Status refused = proto::ToGrpcStatus(g.error());
    gate_.Record(*call, refused);
    return refused;
  }
  FillGrant(*g, response);
  response->set_holder(call->principal.name);
  return grpc::Status::OK;
}

grpc::Status RoverService::ReturnLease(grpc::ServerContext* context,
                                       const v1::ReturnLeaseRequest* request,
                                       v1::ReturnLeaseResponse* response) {
  auto call = gate_.Admit(*context, kReturnLease, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  return gate_.Once(*call, LeaseScope(request->lease().epoch()), response, [&] {
    auto stopped = rover_.ReturnLease(FromProto(request->lease()));
    if (!stopped.ok()) return proto::ToGrpcStatus(stopped.error());
    response->set_stopped_motion(*stopped);
    return grpc::Status::OK;
  });
}

grpc::Status RoverService::ListAudit(grpc::ServerContext* context,
                                     const v1::ListAuditRequest* request,
                                     v1::ListAuditResponse* response) {
  auto call = gate_.Admit(*context, kListAudit, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  if (request->after_sequence() < 0) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "after_sequence: " + std::to_string(request->after_sequence()) + " (expected >= 0)"};
  }
  const int32_t max = request->max_records() == 0 ? 100 : request->max_records();
  if (max < 1 || max > 1000) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "max_records: " + std::to_string(request->max_records()) +
                " (expected 0 for 100, or 1..1000)"};
  }
  const AuditPage page = rover_.audit().After(request->after_sequence(), static_cast<size_t>(max));
  for (const AuditRecord& r : page.records) {
    v1::AuditRecord* out = response->add_records();
    out->set_sequence(r.sequence);
    ToProtoTime(r.rover_t_s, out->mutable_stamp());
    out->set_unix_ns(r.unix_ns);
    if (r.authenticated) {
      api::Principal p{r.principal, r.role, r.method};
      ToProto(p, out->mutable_principal());
    }
    out->set_authenticated(r.authenticated);
    out->set_peer(r.peer);
    out->set_method(r.rpc);
    out->set_request_id(r.request_id);
    out->set_request_sha256(r.digest);
    out->set_code(r.code);
    out->set_message(r.message);
  }
  response->set_first_kept_sequence(page.first_kept);
  response->set_last_sequence(page.last);
  return grpc::Status::OK;
}

}  // namespace terramesh::rover
