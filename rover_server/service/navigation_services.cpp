#include "rover_server/service/navigation_services.hpp"

#include <cmath>
#include <thread>

#include "common/core/text.hpp"
#include "common/planning/cost_function.hpp"
#include "proto/convert/convert.hpp"
#include "proto/convert/status_convert.hpp"
#include "rover_server/service/service_util.hpp"

namespace terramesh::rover {
namespace {

void ToProto(const guidance::Pose2& p, v1::Pose2D* out) {
  out->set_x_m(p.x_m);
  out->set_y_m(p.y_m);
  out->set_yaw_rad(p.yaw_rad);
}

void FillLocalize(const LocalizeOutcome& o, v1::LocalizeResponse* out) {
  proto::ToProto(o.T_map_scanner, out->mutable_t_map_scanner());
  proto::ToProto(o.T_map_scanner_odometry, out->mutable_t_map_scanner_odometry());
  proto::ToProto(o.T_map_base, out->mutable_t_map_base());
  proto::ToProto(o.correction_m, out->mutable_correction_m());
  out->set_correction_yaw_rad(o.correction_yaw_rad);
  auto* icp = out->mutable_icp();
  icp->set_converged(o.icp_converged);
  icp->set_iterations(o.icp_iterations);
  icp->set_inliers(o.icp_inliers);
  icp->set_inlier_ratio(o.icp_inlier_ratio);
  icp->set_rms_m(o.icp_rms_m);
  icp->set_healthy(o.healthy);
  icp->set_health(o.health);
  out->set_applied(o.applied);
  out->set_map_updated(o.map_updated);
  out->set_anchored(o.anchored);
  out->set_map_version(o.map_version);
  out->set_submap_points(o.submap_points);
  for (int64_t s : o.scans_seen) out->add_scans_seen(s);
  out->set_verified_fraction(o.verified_fraction);
  out->set_compute_s(o.compute_s);
  out->set_has_true_pose(o.has_true_pose);
  out->set_position_error_m(o.position_error_m);
  out->set_yaw_error_rad(o.yaw_error_rad);
  if (o.verdict) {
    const localization::FixVerdict& v = *o.verdict;
    auto* f = out->mutable_fix();
    f->set_accepted(v.accepted);
    f->set_refusal(std::string(localization::ToString(v.refusal)));
    f->set_reason(v.reason);
    for (const localization::FixCheck& c : v.checks) {
      auto* pc = f->add_checks();
      pc->set_name(c.name);
      pc->set_value(c.value);
      pc->set_limit(c.limit);
      pc->set_unit(c.unit);
      pc->set_at_least(c.kind == localization::FixCheck::Kind::kAtLeast);
      pc->set_passed(c.passed);
    }
    f->set_converged(v.converged);
    f->set_window(v.window);
    f->set_window_translation_m(v.window_translation_m);
    f->set_window_rotation_rad(v.window_rotation_rad);
    f->set_window_cost_change(v.window_cost_change);
    for (int k = 0; k < 6; ++k) f->add_eigenvalues(v.eigenvalues[k]);
    f->set_constrained_directions(v.constrained_directions);
    for (const std::string& a : v.free_axes) f->add_free_axes(a);
    proto::ToProto(v.covariance, f->mutable_covariance());
    f->set_position_sigma_m(v.position_sigma_m);
    f->set_yaw_sigma_rad(v.yaw_sigma_rad);
    proto::ToProto(v.T_map_scanner_registered, f->mutable_t_map_scanner_registered());
  }
}

v1::SegmentStatus ToProto(SegmentStatus s) {
  switch (s) {
    case SegmentStatus::kPlanned:
      return v1::SEGMENT_STATUS_PLANNED;
    case SegmentStatus::kApproved:
      return v1::SEGMENT_STATUS_APPROVED;
    case SegmentStatus::kRejected:
      return v1::SEGMENT_STATUS_REJECTED;
    case SegmentStatus::kExecuting:
      return v1::SEGMENT_STATUS_EXECUTING;
    case SegmentStatus::kDone:
      return v1::SEGMENT_STATUS_DONE;
    case SegmentStatus::kStopped:
      return v1::SEGMENT_STATUS_STOPPED;
  }
  return v1::SEGMENT_STATUS_UNSPECIFIED;
}

void ToProto(const ApprovalRecord& a, v1::Approval* out) {
  out->set_operator_name(a.operator_name);
  out->mutable_approved_at()->set_unix_ns(ToUnixNanos(a.decided_at));
  if (!a.rejected) out->mutable_expires_at()->set_unix_ns(ToUnixNanos(a.expires_at));
  out->set_segment_hash(a.hash);
  out->set_rejection_reason(a.reason);
}

v1::ExecutionOutcome ToProto(ExecutionOutcome o) {
  switch (o) {
    case ExecutionOutcome::kReached:
      return v1::EXECUTION_OUTCOME_REACHED;
    case ExecutionOutcome::kEmergencyStop:
      return v1::EXECUTION_OUTCOME_EMERGENCY_STOP;
    case ExecutionOutcome::kCancelled:
      return v1::EXECUTION_OUTCOME_CANCELLED;
    case ExecutionOutcome::kApprovalExpired:
      return v1::EXECUTION_OUTCOME_APPROVAL_EXPIRED;
    case ExecutionOutcome::kLeaseLost:
      return v1::EXECUTION_OUTCOME_LEASE_LOST;
    case ExecutionOutcome::kLinkLost:
      return v1::EXECUTION_OUTCOME_LINK_LOST;
    case ExecutionOutcome::kSensorFault:
      return v1::EXECUTION_OUTCOME_SENSOR_FAULT;
    case ExecutionOutcome::kDeadlineExceeded:
      return v1::EXECUTION_OUTCOME_DEADLINE_EXCEEDED;
    case ExecutionOutcome::kTimeout:
      return v1::EXECUTION_OUTCOME_TIMEOUT;
    case ExecutionOutcome::kDriveError:
      return v1::EXECUTION_OUTCOME_DRIVE_ERROR;
  }
  return v1::EXECUTION_OUTCOME_UNSPECIFIED;
}

void FillProgress(const ExecutionProgress& p, v1::ExecutionProgress* out) {
  ToProtoTime(p.t_s, out->mutable_stamp());
  out->set_progress_m(p.progress_m);
  out->set_length_m(p.length_m);
  out->set_cross_track_m(p.cross_track_m);
  proto::ToProto(p.T_map_base_estimated, out->mutable_t_map_base_estimated());
  out->set_has_true_pose(p.T_map_base_true.has_value());
  if (p.T_map_base_true) proto::ToProto(*p.T_map_base_true, out->mutable_t_map_base_true());
  out->set_v_commanded_mps(p.v_commanded_mps);
  out->set_omega_commanded_radps(p.omega_commanded_radps);
  out->set_final_approach(p.final_approach);
}

void FillDone(const ExecutionResult& r, v1::ExecutionDone* out) {
  out->set_outcome(ToProto(r.outcome));
  out->set_message(r.message);
  proto::ToProto(r.T_map_base_estimated, out->mutable_t_map_base_estimated());
  out->set_has_true_pose(r.T_map_base_true.has_value());
  if (r.T_map_base_true) proto::ToProto(*r.T_map_base_true, out->mutable_t_map_base_true());
  out->set_end_error_estimated_m(r.end_error_estimated_m);
  out->set_end_error_true_m(r.end_error_true_m);
  out->set_distance_m(r.distance_m);
  out->set_duration_s(r.duration_s);
  out->set_wall_s(r.wall_s);
  out->set_control_steps(r.control_steps);
  out->set_max_cross_track_m(r.max_cross_track_m);
}

constexpr const char* kLocalize = "terramesh.v1.Localization.Localize";
constexpr const char* kGlobalLocalize = "terramesh.v1.Localization.GlobalLocalize";
constexpr const char* kGetPose = "terramesh.v1.Localization.GetPose";
constexpr const char* kListCostFunctions = "terramesh.v1.Planning.ListCostFunctions";
constexpr const char* kPlanPath = "terramesh.v1.Planning.PlanPath";
constexpr const char* kGetPlan = "terramesh.v1.Planning.GetPlan";
constexpr const char* kApproveSegment = "terramesh.v1.Guidance.ApproveSegment";
constexpr const char* kRejectSegment = "terramesh.v1.Guidance.RejectSegment";
constexpr const char* kExecuteSegment = "terramesh.v1.Guidance.ExecuteSegment";
constexpr const char* kCancelExecution = "terramesh.v1.Guidance.CancelExecution";

grpc::Status DoneStatus(const ExecutionResult& r) {
  if (r.outcome == ExecutionOutcome::kReached) return grpc::Status::OK;
  return {grpc::StatusCode::ABORTED,
          "ExecuteSegment stopped: " + std::string(ToString(r.outcome)) + ": " + r.message};
}

}  // namespace

void ToProto(const KeptPlan& plan, v1::Plan* out) {
  out->set_plan_id(plan.plan_id);
  out->set_map_version(plan.map_version);
  out->set_cost_profile(plan.cost_profile);
  ToProto(plan.start, out->mutable_start_pose());
  out->set_start_z_m(plan.start_z_m);
  proto::ToProto(plan.goal, out->mutable_goal_m());
  for (const auto& w : plan.waypoints) proto::ToProto(w, out->add_waypoints());
  for (const auto& w : plan.raw_waypoints) proto::ToProto(w, out->add_raw_waypoints());
  for (const PlannedSegment& s : plan.segments) {
    v1::Segment* seg = out->add_segments();
    seg->set_index(s.index);
    for (const auto& w : s.waypoints) proto::ToProto(w, seg->add_waypoints());
    seg->set_length_m(s.length_m);
    seg->set_cost(s.cost);
    seg->set_max_slope_rad(s.max_slope_rad);
    ToProto(s.end, seg->mutable_end_pose());
    seg->set_end_z_m(s.end_z_m);
    ToProto(s.start, seg->mutable_start_pose());
    seg->set_hash(s.hash);
    seg->set_status(ToProto(s.status));
    if (s.approval) ToProto(*s.approval, seg->mutable_approval());
    seg->set_outcome(s.outcome);
  }
  out->set_length_m(plan.length_m);
  out->set_raw_length_m(plan.raw_length_m);
  out->set_cost(plan.cost);
  out->set_max_slope_rad(plan.max_slope_rad);
  out->set_nodes_expanded(plan.nodes_expanded);
  out->set_map_faces(plan.map_faces);
  out->set_compute_s(plan.compute_s);
  out->set_algorithm(plan.algorithm == planning::SearchAlgorithm::kDijkstra
                         ? v1::SEARCH_ALGORITHM_DIJKSTRA
                     : plan.algorithm == planning::SearchAlgorithm::kAStar
                         ? v1::SEARCH_ALGORITHM_ASTAR
                         : v1::SEARCH_ALGORITHM_BIDIRECTIONAL_ASTAR);
  switch (plan.direction) {
    case planning::SearchDirection::kForward:
      out->set_direction(v1::SEARCH_DIRECTION_FORWARD);
      break;
    case planning::SearchDirection::kReverse:
      out->set_direction(v1::SEARCH_DIRECTION_REVERSE);
      break;
    case planning::SearchDirection::kBoth:
      out->set_direction(v1::SEARCH_DIRECTION_BOTH);
      break;
    case planning::SearchDirection::kAuto:  // never a result
      out->set_direction(v1::SEARCH_DIRECTION_UNSPECIFIED);
      break;
  }
  out->mutable_planned_at()->set_unix_ns(ToUnixNanos(plan.planned_at));
  out->set_planned_by(plan.planned_by);
  out->set_two_person_rule(plan.two_person_rule);
}

// --- Localization -----------------------------------------------------------------------------

grpc::Status LocalizationService::Localize(grpc::ServerContext* context,
                                           const v1::LocalizeRequest* request,
                                           v1::LocalizeResponse* response) {
  auto call = gate_.Admit(*context, kLocalize, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  return gate_.Once(*call, LeaseScope(request->lease().epoch()), response, [&] {
    if (!CallAlive(context)) return ContextStatus(context, "Localize");
    LocalizeOptions options;
    options.dry_run = request->dry_run();
    options.skip_map_update = request->skip_map_update();
    auto r = rover_.Localize(FromProto(request->lease()), request->scan_id(), options,
                             [&] { return CallAlive(context); });
    if (!r.ok()) {
      return CallAlive(context) ? proto::ToGrpcStatus(r.error())
                                : ContextStatus(context, "Localize");
    }
    FillLocalize(*r, response);
    return grpc::Status::OK;
  });
}

grpc::Status LocalizationService::GlobalLocalize(grpc::ServerContext* context,
                                                 const v1::GlobalLocalizeRequest* request,
                                                 v1::LocalizeResponse* response) {
  auto call = gate_.Admit(*context, kGlobalLocalize, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  return gate_.Once(*call, LeaseScope(request->lease().epoch()), response, [&] {
    if (!CallAlive(context)) return ContextStatus(context, "GlobalLocalize");
    auto r =
        rover_.GlobalLocalize(FromProto(request->lease()), request->scan_id(), request->dry_run(),
                              request->seed(), [&] { return CallAlive(context); });
    if (!r.ok()) {
      return CallAlive(context) ? proto::ToGrpcStatus(r.error())
                                : ContextStatus(context, "GlobalLocalize");
    }
    FillLocalize(*r, response);
    return grpc::Status::OK;
  });
}

grpc::Status LocalizationService::GetPose(grpc::ServerContext* context,
                                          const v1::GetPoseRequest* request,
                                          v1::PoseEstimate* response) {
  auto call = gate_.Admit(*context, kGetPose, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  const PoseReport p = rover_.Pose();
  ToProtoTime(p.t_s, response->mutable_stamp());
  proto::ToProto(p.T_map_base, response->mutable_t_map_base());
  proto::ToProto(p.covariance, response->mutable_covariance());
  response->set_has_true_pose(p.T_map_base_true.has_value());
  if (p.T_map_base_true) proto::ToProto(*p.T_map_base_true, response->mutable_t_map_base_true());
  response->set_lost(p.lost);
  response->set_source(p.source);
  response->set_distance_since_fix_m(p.distance_since_fix_m);
  return grpc::Status::OK;
}

// --- Planning ---------------------------------------------------------------------------------

grpc::Status PlanningService::ListCostFunctions(grpc::ServerContext* context,
                                                const v1::ListCostFunctionsRequest* request,
                                                v1::ListCostFunctionsResponse* response) {
  auto call = gate_.Admit(*context, kListCostFunctions, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  for (const planning::CostFunctionSpec& f : planning::ListCostFunctions()) {
    v1::CostFunction* out = response->add_functions();
    out->set_name(f.name);
    out->set_description(f.description);
    for (const planning::CostParameterSpec& p : f.parameters) {
      v1::CostParameter* q = out->add_parameters();
      q->set_name(p.name);
      q->set_unit(p.unit);
      q->set_default_value(p.default_value);
      q->set_min_value(p.min_value);
      q->set_max_value(p.max_value);
      q->set_description(p.description);
    }
  }
  return grpc::Status::OK;
}

grpc::Status PlanningService::PlanPath(grpc::ServerContext* context,
                                       const v1::PlanPathRequest* request, v1::Plan* response) {
  auto call = gate_.Admit(*context, kPlanPath, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  return gate_.Once(*call, LeaseScope(request->lease().epoch()), response, [&] {
    if (!CallAlive(context)) return ContextStatus(context, "PlanPath");
    PlanOptions options;
    options.goal_x_m = request->goal_x_m();
    options.goal_y_m = request->goal_y_m();
    if (request->has_goal_z()) options.goal_z_m = request->goal_z_m();
    options.cost_function = request->cost_function();
    for (const auto& [k, v] : request->parameters()) options.parameters[k] = v;
    switch (request->algorithm()) {
      case v1::SEARCH_ALGORITHM_DIJKSTRA:
        options.algorithm = planning::SearchAlgorithm::kDijkstra;
        break;
      case v1::SEARCH_ALGORITHM_ASTAR:
        options.algorithm = planning::SearchAlgorithm::kAStar;
        break;
      case v1::SEARCH_ALGORITHM_UNSPECIFIED:
      case v1::SEARCH_ALGORITHM_BIDIRECTIONAL_ASTAR:
        options.algorithm = planning::SearchAlgorithm::kBidirectionalAStar;
        break;
      default:  // a value this server does not know is refused, never run as the default
        return grpc::Status{grpc::StatusCode::INVALID_ARGUMENT,
                            "algorithm: " + std::to_string(request->algorithm()) +
                                " is not a SearchAlgorithm this rover knows (0-3)"};
    }
    options.skip_simplification = request->skip_simplification();
    options.segment_min_length_m = request->segment_min_length_m();
    options.segment_max_length_m = request->segment_max_length_m();
    options.two_person_rule = request->two_person_rule();
    if (request->cost_function().size() > 64) {
      return grpc::Status{grpc::StatusCode::INVALID_ARGUMENT,
                          "cost_function: " + Quote(request->cost_function()) +
                              " is not a cost function name (at most 64 bytes)"};
    }
    if (request->parameters_size() > 32) {
      return grpc::Status{
          grpc::StatusCode::INVALID_ARGUMENT,
          "parameters: " + std::to_string(request->parameters_size()) + " given (at most 32)"};
    }
    auto plan = rover_.PlanPath(FromProto(request->lease()), call->principal, options,
                                [&] { return CallAlive(context); });
    if (!plan.ok()) {
      return CallAlive(context) ? proto::ToGrpcStatus(plan.error())
                                : ContextStatus(context, "PlanPath");
    }
    ToProto(*plan, response);
    return grpc::Status::OK;
  });
}

grpc::Status PlanningService::GetPlan(grpc::ServerContext* context,
                                      const v1::GetPlanRequest* request, v1::Plan* response) {
  auto call = gate_.Admit(*context, kGetPlan, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  auto plan = rover_.GetPlan(request->plan_id());
  if (!plan.ok()) return proto::ToGrpcStatus(plan.error());
  ToProto(*plan, response);
  return grpc::Status::OK;
}

// --- Guidance ---------------------------------------------------------------------------------

grpc::Status GuidanceService::ApproveSegment(grpc::ServerContext* context,
                                             const v1::ApproveSegmentRequest* request,
                                             v1::ApproveSegmentResponse* response) {
  auto call = gate_.Admit(*context, kApproveSegment, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  return gate_.Once(*call, LeaseScope(request->lease().epoch()), response, [&] {
    const double valid = request->valid_for_s() == 0.0 ? 600.0 : request->valid_for_s();
    auto a = rover_.ApproveSegment(FromProto(request->lease()), call->principal, request->plan_id(),
                                   request->segment_index(), request->segment_hash(), valid);
    if (!a.ok()) return proto::ToGrpcStatus(a.error());
    ToProto(*a, response->mutable_approval());
    return grpc::Status::OK;
  });
}

grpc::Status GuidanceService::RejectSegment(grpc::ServerContext* context,
                                            const v1::RejectSegmentRequest* request,
                                            v1::RejectSegmentResponse* response) {
  auto call = gate_.Admit(*context, kRejectSegment, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  return gate_.Once(*call, LeaseScope(request->lease().epoch()), response, [&] {
    if (Status s = CheckText("reason", request->reason(), kReasonLimit); !s.ok()) {
      return proto::ToGrpcStatus(s.error());
    }
    auto r = rover_.RejectSegment(FromProto(request->lease()), call->principal, request->plan_id(),
                                  request->segment_index(), request->reason());
    if (!r.ok()) return proto::ToGrpcStatus(r.error());
    ToProto(*r, response->mutable_rejection());
    return grpc::Status::OK;
  });
}

grpc::Status GuidanceService::ExecuteSegment(
    grpc::ServerContext* context, const v1::ExecuteSegmentRequest* request,
    grpc::ServerWriter<v1::ExecuteSegmentResponse>* writer) {
  auto call = gate_.Admit(*context, kExecuteSegment, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  const grpc::Status status = RunExecute(*call, context, request, writer);
  gate_.Record(*call, status);
  return status;
}

grpc::Status GuidanceService::RunExecute(const Call& call, grpc::ServerContext* context,
                                         const v1::ExecuteSegmentRequest* request,
                                         grpc::ServerWriter<v1::ExecuteSegmentResponse>* writer) {
  const double rate = request->progress_rate_hz() == 0.0 ? 5.0 : request->progress_rate_hz();
  if (!std::isfinite(rate) || rate <= 0.0 || rate > 50.0) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "progress_rate_hz: " + std::to_string(request->progress_rate_hz()) +
                " (expected 0 for 5 Hz, or up to 50 Hz)"};
  }
  // The caller's own namespace: another principal's id never attaches to this execution.
  const RequestKey key = KeyOf(call, LeaseScope(request->lease().epoch()));
  const std::string map_key = key.scope + '\0' + key.request_id;
  std::shared_ptr<Execution> execution;
  bool owner = true;
  if (!request->request_id().empty()) {
    std::lock_guard lock(mutex_);
    if (auto it = executions_.find(map_key); it != executions_.end()) {
      if (it->second.digest != key.digest) {
        return {grpc::StatusCode::ALREADY_EXISTS,
                "ExecuteSegment request_id " + Quote(request->request_id()) +
                    " was already used for another segment; use a new id"};
      }
      execution = it->second.execution;
      owner = false;  // a retry: watch (or replay) the execution the first call started
    }
  }
  if (!execution) {
    auto started = rover_.ExecuteSegment(FromProto(request->lease()), request->plan_id(),
                                         request->segment_index(), request->segment_hash());
    if (!started.ok()) return proto::ToGrpcStatus(started.error());
    execution = *started;
    if (!request->request_id().empty()) {
      std::lock_guard lock(mutex_);
      executions_[map_key] = KeptExecution{key.digest, execution};
      order_.push_back(map_key);
      while (order_.size() > 256) {
        executions_.erase(order_.front());
        order_.pop_front();
      }
    }
  }
  const auto period = std::chrono::milliseconds(static_cast<int64_t>(std::ceil(1e3 / rate)));
  v1::ExecuteSegmentResponse message;
  // The first message says the drive started, where from (on the lockstep clock a short segment
  // may be driven before the first progress period).
  if (owner) {
    FillProgress(execution->start_progress(), message.mutable_progress());
    writer->Write(message);
  }
  while (true) {
    // Wake at the next progress message or at the call's deadline, whichever is first.
    auto wait = period;
    const auto to_deadline = std::chrono::duration_cast<std::chrono::milliseconds>(
        context->deadline() - std::chrono::system_clock::now());
    if (to_deadline < wait) wait = std::max(std::chrono::milliseconds(0), to_deadline);
    if (auto done = execution->WaitDone(wait)) {
      message.Clear();
      FillDone(*done, message.mutable_done());
      if (owner && request->survey_at_end() && done->outcome == ExecutionOutcome::kReached) {
        v1::SurveyReport* report = message.mutable_done()->mutable_survey();
        auto survey =
            rover_.Survey(FromProto(request->lease()), [&] { return CallAlive(context); });
        if (!survey.ok()) {
          report->set_error(survey.error().ToString());
        } else {
          report->set_scan_id(survey->scan_id);
          report->set_mesh_faces(survey->mesh_faces);
          report->set_localized(survey->fix.map_updated);
          report->set_health(survey->fix.health);
          proto::ToProto(survey->fix.correction_m, report->mutable_correction_m());
          report->set_correction_yaw_rad(survey->fix.correction_yaw_rad);
          report->set_map_version(survey->fix.map_version);
          report->set_position_error_m(survey->fix.position_error_m);
        }
      }
      writer->Write(message);
      return DoneStatus(*done);
    }
    if (!CallAlive(context)) {
      if (!owner) return ContextStatus(context, "ExecuteSegment");
      // The client's deadline timer fires a little before the server's (the server counts the
      // timeout from the request's arrival), so a call cancelled this close to its deadline was
      // ended by the deadline.
      constexpr auto kDeadlineMargin = std::chrono::milliseconds(250);
      const bool deadline =
          std::chrono::system_clock::now() + kDeadlineMargin >= context->deadline();
      execution->RequestStop(
          deadline ? ExecutionOutcome::kDeadlineExceeded : ExecutionOutcome::kCancelled,
          deadline ? "the ExecuteSegment call's deadline passed"
                   : "the ExecuteSegment call was cancelled");
      auto done = execution->WaitDone(std::chrono::seconds(10));
      if (done) {
        message.Clear();
        FillDone(*done, message.mutable_done());
        writer->Write(message);
      }
      return ContextStatus(context, "ExecuteSegment");
    }
    message.Clear();
    FillProgress(execution->progress(), message.mutable_progress());
    writer->Write(message);  // a failed write shows up as a cancelled context next round
  }
}

grpc::Status GuidanceService::CancelExecution(grpc::ServerContext* context,
                                              const v1::CancelExecutionRequest* request,
                                              v1::CancelExecutionResponse* response) {
  // Not replayed: stopping is always done now (a retry stops whatever runs then).
  auto call = gate_.Admit(*context, kCancelExecution, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  auto e =
      rover_.CancelExecution(call->principal.name, ExecutionOutcome::kCancelled, "CancelExecution");
  response->set_was_driving(e != nullptr);
  if (e) {
    response->set_plan_id(e->plan_id());
    response->set_segment_index(e->segment_index());
    e->WaitDone(std::chrono::seconds(10));
  }
  gate_.Record(*call, grpc::Status::OK);
  return grpc::Status::OK;
}

}  // namespace terramesh::rover
