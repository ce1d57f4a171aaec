// RoverLink over gRPC (docs/api.md): each method builds the request, makes the call with a
// deadline, and converts the reply into the model's plain reports (proto/convert for poses,
// scans and mesh chunks). gRPC stubs are thread-safe, so one link serves several threads.
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "ground_app/link/rover_link.hpp"
#include "proto/convert/convert.hpp"
#include "proto/convert/mesh_chunks.hpp"
#include "proto/convert/scan_chunks.hpp"
#include "proto/convert/status_convert.hpp"
#include "terramesh/v1/guidance.grpc.pb.h"
#include "terramesh/v1/localization.grpc.pb.h"
#include "terramesh/v1/mapping.grpc.pb.h"
#include "terramesh/v1/planning.grpc.pb.h"
#include "terramesh/v1/rover.grpc.pb.h"

namespace terramesh::ground {
namespace {

std::chrono::system_clock::time_point After(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(seconds));
}

RoverState FromProto(v1::RoverState s) {
  switch (s) {
    case v1::ROVER_STATE_IDLE:
      return RoverState::kIdle;
    case v1::ROVER_STATE_SCANNING:
      return RoverState::kScanning;
    case v1::ROVER_STATE_MAPPING:
      return RoverState::kMapping;
    case v1::ROVER_STATE_LOCALIZING:
      return RoverState::kLocalizing;
    case v1::ROVER_STATE_PLANNING:
      return RoverState::kPlanning;
    case v1::ROVER_STATE_AWAITING_APPROVAL:
      return RoverState::kAwaitingApproval;
    case v1::ROVER_STATE_DRIVING:
      return RoverState::kDriving;
    case v1::ROVER_STATE_E_STOPPED:
      return RoverState::kEStopped;
    case v1::ROVER_STATE_FAULT:
      return RoverState::kFault;
    default:
      return RoverState::kUnknown;
  }
}

// "EXECUTION_OUTCOME_REACHED" -> "reached".
std::string EnumTail(const std::string& name, const std::string& prefix) {
  std::string s = name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

double PositionSigma(const v1::Covariance6& covariance) {
  auto c = proto::FromProto(covariance);
  if (!c.ok()) return 0.0;
  return std::sqrt(std::max(0.0, (*c)(0, 0) + (*c)(1, 1) + (*c)(2, 2)));
}

// The pose at `field`, or an error naming it.
Result<Pose3> PoseOf(const v1::Pose3& p, const char* field) { return proto::FromProto(p, field); }

v1::LeaseToken ToProto(const LeaseToken& lease) {
  v1::LeaseToken t;
  t.set_lease_id(lease.lease_id);
  t.set_epoch(lease.epoch);
  return t;
}

std::vector<Eigen::Vector3d> Points(const google::protobuf::RepeatedPtrField<v1::Vector3>& pts) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(pts.size()));
  for (const auto& p : pts) out.push_back(proto::FromProto(p));
  return out;
}

Result<PlanReport> FromProto(const v1::Plan& p) {
  PlanReport out;
  out.plan_id = p.plan_id();
  out.map_version = p.map_version();
  out.cost_profile = p.cost_profile();
  out.start_m = {p.start_pose().x_m(), p.start_pose().y_m(), p.start_z_m()};
  out.goal_m = proto::FromProto(p.goal_m());
  out.waypoints_map = Points(p.waypoints());
  out.length_m = p.length_m();
  out.cost = p.cost();
  out.max_slope_rad = p.max_slope_rad();
  out.nodes_expanded = p.nodes_expanded();
  out.compute_s = p.compute_s();
  out.planned_by = p.planned_by();
  out.two_person_rule = p.two_person_rule();
  for (const auto& s : p.segments()) {
    SegmentReport seg;
    seg.index = s.index();
    seg.waypoints_map = Points(s.waypoints());
    seg.length_m = s.length_m();
    seg.cost = s.cost();
    seg.max_slope_rad = s.max_slope_rad();
    seg.hash = s.hash();
    seg.start_pose = {s.start_pose().x_m(), s.start_pose().y_m(), s.start_pose().yaw_rad()};
    seg.end_pose = {s.end_pose().x_m(), s.end_pose().y_m(), s.end_pose().yaw_rad()};
    seg.status = EnumTail(v1::SegmentStatus_Name(s.status()), "SEGMENT_STATUS_");
    seg.decided_by = s.approval().operator_name();
    seg.rejection_reason = s.approval().rejection_reason();
    for (const auto& w : seg.waypoints_map) {
      if (!w.allFinite()) {
        return DataLoss("plan " + std::to_string(p.plan_id()) + " segment " +
                        std::to_string(s.index()) + ": a non-finite waypoint");
      }
    }
    out.segments.push_back(std::move(seg));
  }
  return out;
}

ApprovalReport FromProto(const v1::Approval& a) {
  ApprovalReport out;
  out.operator_name = a.operator_name();
  out.decided_at = proto::FromProto(a.approved_at());
  out.expires_at = proto::FromProto(a.expires_at());
  out.segment_hash = a.segment_hash();
  out.rejection_reason = a.rejection_reason();
  return out;
}

Result<TelemetryReport> FromProto(const v1::Telemetry& t) {
  TelemetryReport out;
  out.sequence = t.sequence();
  out.stamp = proto::FromProto(t.stamp());
  out.state = FromProto(t.state());
  auto est = PoseOf(t.t_map_base_estimated(), "telemetry.t_map_base_estimated");
  if (!est.ok()) return est.error();
  out.T_map_base_estimated = *est;
  if (t.has_true_pose()) {
    auto truth = PoseOf(t.t_map_base_true(), "telemetry.t_map_base_true");
    if (!truth.ok()) return truth.error();
    out.T_map_base_true = *truth;
  }
  out.position_sigma_m = PositionSigma(t.covariance());
  out.v_measured_mps = t.v_measured_mps();
  out.omega_measured_radps = t.omega_measured_radps();
  out.cross_track_m = t.cross_track_m();
  out.alpha_rad = t.alpha_rad();
  out.plan_id = t.plan_id();
  out.segment_index = t.segment_index();
  out.dropped = t.dropped();
  for (const auto& e : t.events()) {
    out.events.push_back({proto::FromProto(e.stamp()), e.kind(), e.message(), e.sequence()});
  }
  return out;
}

class GrpcTelemetryStream final : public TelemetryStream {
 public:
  GrpcTelemetryStream(v1::Rover::Stub* stub, double rate_hz, bool lossless,
                      const std::string& address, const std::string& token) {
    if (!token.empty()) context_.AddMetadata("authorization", "Bearer " + token);
    thread_ = std::thread([this, stub, rate_hz, lossless, address] {
      v1::StreamTelemetryRequest request;
      request.set_rate_hz(rate_hz);
      request.set_queue_depth(256);
      request.set_lossless(lossless);
      auto reader = stub->StreamTelemetry(&context_, request);
      v1::Telemetry message;
      while (reader->Read(&message)) {
        auto report = FromProto(message);
        std::lock_guard<std::mutex> lock(mutex_);
        if (report.ok()) {
          samples_.push_back(std::move(*report));
        } else {
          ++bad_;
        }
        first_ = true;
        first_cv_.notify_all();
      }
      const grpc::Status status = reader->Finish();
      std::lock_guard<std::mutex> lock(mutex_);
      if (!cancelled_) {
        ended_ = status.ok()
                     ? Status(Unavailable("StreamTelemetry on " + address + ": ended"))
                     : Status(proto::FromGrpcStatus(status, "StreamTelemetry on " + address));
      }
      first_ = true;
      first_cv_.notify_all();
    });
  }
  // Until the first sample (the rover now) arrived: from then on nothing later is missed.
  Status WaitForFirst(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!first_cv_.wait_for(lock, timeout, [this] { return first_; })) {
      return Unavailable("StreamTelemetry: no first sample within " +
                         std::to_string(timeout.count()) + " ms");
    }
    return ended_;
  }
  ~GrpcTelemetryStream() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cancelled_ = true;
    }
    context_.TryCancel();
    thread_.join();
  }
  std::vector<TelemetryReport> Drain() override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<TelemetryReport> out(samples_.begin(), samples_.end());
    samples_.clear();
    return out;
  }
  Status status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return ended_;
  }

 private:
  grpc::ClientContext context_;
  mutable std::mutex mutex_;
  std::deque<TelemetryReport> samples_;
  int64_t bad_ = 0;
  bool cancelled_ = false;
  bool first_ = false;
  std::condition_variable first_cv_;
  Status ended_ = Status::Ok();
  std::thread thread_;
};

class GrpcRoverLink final : public RoverLink {
 public:
  GrpcRoverLink(std::string address, std::shared_ptr<grpc::Channel> channel,
                const GrpcLinkOptions& options)
      : address_(std::move(address)),
        channel_(std::move(channel)),
        mapping_(v1::Mapping::NewStub(channel_)),
        rover_(v1::Rover::NewStub(channel_)),
        localization_(v1::Localization::NewStub(channel_)),
        planning_(v1::Planning::NewStub(channel_)),
        guidance_(v1::Guidance::NewStub(channel_)),
        options_(options) {}

  const std::string& address() const override { return address_; }

  // Every call: its deadline, and the bearer token when the link has one (sent per call, so it
  // also reaches a rover without TLS on loopback).
  void Prepare(grpc::ClientContext& context, double timeout_s) const {
    context.set_deadline(After(timeout_s));
    if (!options_.credentials.token.empty()) {
      context.AddMetadata("authorization", "Bearer " + options_.credentials.token);
    }
  }

  Status WaitForConnection(double timeout_s) override {
    if (channel_->WaitForConnected(After(timeout_s))) return Status::Ok();
    std::ostringstream seconds;
    seconds << timeout_s;
    return Unavailable("rover server " + address_ + ": no answer within " + seconds.str() + " s");
  }

  Result<AcquireReport> AcquireScan(const LeaseToken& lease, uint64_t noise_seed,
                                    const std::function<bool(const ProgressEvent&)>& on_progress,
                                    const std::string& request_id) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::AcquireScanRequest request;
    request.set_noise_seed(noise_seed);
    request.set_request_id(request_id);
    *request.mutable_lease() = ToProto(lease);
    auto reader = mapping_->AcquireScan(&context, request);
    v1::AcquireScanResponse message;
    bool cancelled = false;
    bool have_done = false;
    AcquireReport report;
    Status bad_message = Status::Ok();
    while (reader->Read(&message)) {
      if (message.has_progress()) {
        if (cancelled || !on_progress) continue;
        const auto& p = message.progress();
        if (!on_progress({p.fraction(), p.stage(), p.elapsed_s()})) {
          cancelled = true;
          context.TryCancel();
        }
      } else if (message.has_done()) {
        const auto& d = message.done();
        auto stats = proto::FromProto(d.stats());
        auto T = proto::FromProto(d.t_map_base_true(), "done.t_map_base_true");
        if (!stats.ok()) {
          bad_message = stats.error();
        } else if (!T.ok()) {
          bad_message = T.error();
        } else {
          report.stats = *stats;
          report.noise_seed = d.noise_seed();
          report.T_map_base_true = *T;
          report.compute_s = d.compute_s();
          have_done = true;
        }
      }
    }
    const grpc::Status status = reader->Finish();
    if (cancelled) return FailedPrecondition("AcquireScan on " + address_ + ": cancelled");
    if (!status.ok()) return proto::FromGrpcStatus(status, "AcquireScan on " + address_);
    if (!bad_message.ok()) {
      return DataLoss("AcquireScan on " + address_ +
                      ": bad final message: " + bad_message.error().message);
    }
    if (!have_done) {
      return DataLoss("AcquireScan on " + address_ + ": the stream ended without the scan's id");
    }
    return report;
  }

  Result<FetchedScan> GetScan(int64_t scan_id, int32_t max_points_per_chunk) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::GetScanRequest request;
    request.set_scan_id(scan_id);
    request.set_max_points_per_chunk(max_points_per_chunk);
    auto reader = mapping_->GetScan(&context, request);
    v1::ScanChunk chunk;
    proto::ScanAssembler assembler;
    Status failed = Status::Ok();
    ScanStats stats;
    while (reader->Read(&chunk)) {
      if (!failed.ok()) continue;
      if (chunk.chunk_index() == 0 && chunk.has_stats()) {
        auto s = proto::FromProto(chunk.stats());
        if (s.ok()) stats = *s;
      }
      failed = assembler.Add(chunk);
      if (!failed.ok()) context.TryCancel();
    }
    const grpc::Status status = reader->Finish();
    const std::string what = "GetScan " + std::to_string(scan_id) + " on " + address_;
    if (!failed.ok()) return Error{failed.error().code, what + ": " + failed.error().message};
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    const int32_t chunks = assembler.chunks_received();
    auto scan = assembler.Finish();
    if (!scan.ok()) return Error{scan.error().code, what + ": " + scan.error().message};
    FetchedScan out;
    out.scan = std::move(scan).value();
    out.stats = stats;
    out.chunks = chunks;
    return out;
  }

  Result<std::vector<ScanStats>> ListScans() override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::ListScansResponse response;
    const grpc::Status status = mapping_->ListScans(&context, {}, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "ListScans on " + address_);
    std::vector<ScanStats> out;
    for (const auto& s : response.scans()) {
      auto stats = proto::FromProto(s);
      if (!stats.ok()) return DataLoss("ListScans on " + address_ + ": " + stats.error().message);
      out.push_back(*stats);
    }
    return out;
  }

  Result<MeshBuildReport> BuildMesh(
      const std::string& request_id, const LeaseToken& lease, int64_t scan_id,
      const std::function<void(const ProgressEvent&)>& on_progress) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::BuildMeshRequest request;
    request.set_request_id(request_id);
    *request.mutable_lease() = ToProto(lease);
    request.set_scan_id(scan_id);
    auto reader = mapping_->BuildMesh(&context, request);
    v1::BuildMeshResponse message;
    bool have_done = false;
    MeshBuildReport out;
    Status bad = Status::Ok();
    while (reader->Read(&message)) {
      if (message.has_progress()) {
        if (on_progress) {
          on_progress({message.progress().fraction(), message.progress().stage(),
                       message.progress().elapsed_s()});
        }
      } else if (message.has_done()) {
        const auto& d = message.done();
        out.scan_id = scan_id;
        out.vertices = d.stats().vertices();
        out.faces = d.stats().faces();
        out.frame = d.stats().frame();
        auto T = PoseOf(d.stats().t_map_mesh(), "mesh.stats.t_map_mesh");
        if (!T.ok()) {
          bad = T.error();
        } else {
          out.T_map_mesh = *T;
        }
        out.crc32 = d.stats().crc32();
        out.points = d.points();
        out.delaunay_triangles = d.delaunay_triangles();
        out.removed_cv = d.removed_cv();
        out.removed_perimeter = d.removed_perimeter();
        out.decimated_triangles = d.decimated_triangles();
        out.total_s = d.total_s();
        have_done = true;
      }
    }
    const grpc::Status status = reader->Finish();
    const std::string what = "BuildMesh of scan " + std::to_string(scan_id) + " on " + address_;
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    if (!bad.ok()) return DataLoss(what + ": " + bad.error().message);
    if (!have_done) return DataLoss(what + ": the stream ended without the mesh");
    return out;
  }

  Result<FetchedMesh> GetMesh(int64_t scan_id) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::GetMeshRequest request;
    if (scan_id > 0) {
      request.set_scan_id(scan_id);
    } else {
      request.set_composite_map(true);
    }
    auto reader = mapping_->GetMesh(&context, request);
    v1::MeshChunk chunk;
    proto::MeshAssembler assembler;
    Status failed = Status::Ok();
    while (reader->Read(&chunk)) {
      if (!failed.ok()) continue;
      failed = assembler.Add(chunk);
      if (!failed.ok()) context.TryCancel();
    }
    const grpc::Status status = reader->Finish();
    const std::string what =
        (scan_id > 0 ? "GetMesh of scan " + std::to_string(scan_id) : std::string("GetMesh map")) +
        " on " + address_;
    if (!failed.ok()) return Error{failed.error().code, what + ": " + failed.error().message};
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    FetchedMesh out;
    out.chunks = assembler.chunks_received();
    out.frame = assembler.stats().frame();
    out.map_version = assembler.stats().map_version();
    auto T = PoseOf(assembler.stats().t_map_mesh(), "mesh.stats.t_map_mesh");
    if (!T.ok()) return DataLoss(what + ": " + T.error().message);
    out.T_map_mesh = *T;
    auto mesh = assembler.Finish();
    if (!mesh.ok()) return Error{mesh.error().code, what + ": " + mesh.error().message};
    out.mesh = std::move(*mesh);
    return out;
  }

  Result<MapReport> GetMap() override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::MapInfo info;
    const grpc::Status status = mapping_->GetMap(&context, {}, &info);
    if (!status.ok()) return proto::FromGrpcStatus(status, "GetMap on " + address_);
    MapReport out;
    out.map_version = info.map_version();
    out.composite_faces = info.composite_faces();
    for (const auto& s : info.scans()) {
      auto T = PoseOf(s.t_map_scanner(), "map.scans.t_map_scanner");
      if (!T.ok()) return DataLoss("GetMap on " + address_ + ": " + T.error().message);
      out.scans.push_back({s.scan_id(), *T, s.faces()});
    }
    return out;
  }

  Result<LocalizeReport> Localize(const std::string& request_id, const LeaseToken& lease,
                                  int64_t scan_id) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::LocalizeRequest request;
    request.set_request_id(request_id);
    *request.mutable_lease() = ToProto(lease);
    request.set_scan_id(scan_id);
    v1::LocalizeResponse r;
    const grpc::Status status = localization_->Localize(&context, request, &r);
    const std::string what = "Localize scan " + std::to_string(scan_id) + " on " + address_;
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    LocalizeReport out;
    auto scanner = PoseOf(r.t_map_scanner(), "t_map_scanner");
    auto base = PoseOf(r.t_map_base(), "t_map_base");
    if (!scanner.ok()) return DataLoss(what + ": " + scanner.error().message);
    if (!base.ok()) return DataLoss(what + ": " + base.error().message);
    out.T_map_scanner = *scanner;
    out.T_map_base = *base;
    out.correction_m = proto::FromProto(r.correction_m());
    out.correction_yaw_rad = r.correction_yaw_rad();
    out.converged = r.icp().converged();
    out.healthy = r.icp().healthy();
    out.health = r.icp().health();
    out.rms_m = r.icp().rms_m();
    out.inlier_ratio = r.icp().inlier_ratio();
    out.applied = r.applied();
    out.map_updated = r.map_updated();
    out.anchored = r.anchored();
    out.map_version = r.map_version();
    out.compute_s = r.compute_s();
    out.has_true_pose = r.has_true_pose();
    out.position_error_m = r.position_error_m();
    out.yaw_error_rad = r.yaw_error_rad();
    return out;
  }

  Result<std::vector<CostFunctionInfo>> ListCostFunctions() override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::ListCostFunctionsResponse r;
    const grpc::Status status = planning_->ListCostFunctions(&context, {}, &r);
    if (!status.ok()) return proto::FromGrpcStatus(status, "ListCostFunctions on " + address_);
    std::vector<CostFunctionInfo> out;
    for (const auto& f : r.functions()) {
      CostFunctionInfo info{f.name(), f.description(), {}};
      for (const auto& p : f.parameters()) {
        info.parameters.push_back(
            {p.name(), p.unit(), p.default_value(), p.min_value(), p.max_value(), p.description()});
      }
      out.push_back(std::move(info));
    }
    return out;
  }

  Result<PlanReport> PlanPath(const PlanRequest& request) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::PlanPathRequest r;
    r.set_request_id(request.request_id);
    r.set_goal_x_m(request.goal_x_m);
    r.set_goal_y_m(request.goal_y_m);
    r.set_cost_function(request.cost_function);
    for (const auto& [name, value] : request.parameters) (*r.mutable_parameters())[name] = value;
    r.set_segment_min_length_m(request.segment_min_length_m);
    r.set_segment_max_length_m(request.segment_max_length_m);
    *r.mutable_lease() = ToProto(request.lease);
    r.set_two_person_rule(request.two_person_rule);
    v1::Plan plan;
    const grpc::Status status = planning_->PlanPath(&context, r, &plan);
    const std::string what = "PlanPath on " + address_;
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    auto out = FromProto(plan);
    if (!out.ok()) return DataLoss(what + ": " + out.error().message);
    return out;
  }

  Result<PlanReport> GetPlan(int64_t plan_id) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::GetPlanRequest r;
    r.set_plan_id(plan_id);
    v1::Plan plan;
    const grpc::Status status = planning_->GetPlan(&context, r, &plan);
    const std::string what = "GetPlan " + std::to_string(plan_id) + " on " + address_;
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    auto out = FromProto(plan);
    if (!out.ok()) return DataLoss(what + ": " + out.error().message);
    return out;
  }

  Result<ApprovalReport> ApproveSegment(const std::string& request_id, const LeaseToken& lease,
                                        int64_t plan_id, int32_t segment_index,
                                        uint64_t segment_hash, double valid_for_s) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::ApproveSegmentRequest r;
    r.set_request_id(request_id);
    *r.mutable_lease() = ToProto(lease);
    r.set_plan_id(plan_id);
    r.set_segment_index(segment_index);
    r.set_segment_hash(segment_hash);
    r.set_valid_for_s(valid_for_s);
    v1::ApproveSegmentResponse response;
    const grpc::Status status = guidance_->ApproveSegment(&context, r, &response);
    if (!status.ok()) {
      return proto::FromGrpcStatus(status, "ApproveSegment " + std::to_string(segment_index) +
                                               " of plan " + std::to_string(plan_id) + " on " +
                                               address_);
    }
    return FromProto(response.approval());
  }

  Result<ApprovalReport> RejectSegment(const std::string& request_id, const LeaseToken& lease,
                                       int64_t plan_id, int32_t segment_index,
                                       const std::string& reason) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::RejectSegmentRequest r;
    r.set_request_id(request_id);
    *r.mutable_lease() = ToProto(lease);
    r.set_plan_id(plan_id);
    r.set_segment_index(segment_index);
    r.set_reason(reason);
    v1::RejectSegmentResponse response;
    const grpc::Status status = guidance_->RejectSegment(&context, r, &response);
    if (!status.ok()) {
      return proto::FromGrpcStatus(status, "RejectSegment " + std::to_string(segment_index) +
                                               " of plan " + std::to_string(plan_id) + " on " +
                                               address_);
    }
    return FromProto(response.rejection());
  }

  Result<ExecutionReport> ExecuteSegment(
      const std::string& request_id, const LeaseToken& lease, int64_t plan_id,
      int32_t segment_index, uint64_t segment_hash,
      const std::function<bool(const ExecutionProgressReport&)>& on_progress) override {
    grpc::ClientContext context;
    Prepare(context, options_.call_timeout_s);
    v1::ExecuteSegmentRequest r;
    r.set_request_id(request_id);
    *r.mutable_lease() = ToProto(lease);
    r.set_plan_id(plan_id);
    r.set_segment_index(segment_index);
    r.set_segment_hash(segment_hash);
    r.set_progress_rate_hz(5.0);
    auto reader = guidance_->ExecuteSegment(&context, r);
    v1::ExecuteSegmentResponse message;
    bool have_done = false;
    bool cancelled = false;
    ExecutionReport out;
    Status bad = Status::Ok();
    while (reader->Read(&message)) {
      if (message.has_progress()) {
        if (!on_progress || cancelled) continue;
        const auto& p = message.progress();
        ExecutionProgressReport report;
        report.stamp = proto::FromProto(p.stamp());
        report.progress_m = p.progress_m();
        report.length_m = p.length_m();
        report.cross_track_m = p.cross_track_m();
        auto est = PoseOf(p.t_map_base_estimated(), "progress.t_map_base_estimated");
        if (est.ok()) report.T_map_base_estimated = *est;
        if (p.has_true_pose()) {
          auto truth = PoseOf(p.t_map_base_true(), "progress.t_map_base_true");
          if (truth.ok()) report.T_map_base_true = *truth;
        }
        report.v_commanded_mps = p.v_commanded_mps();
        report.final_approach = p.final_approach();
        if (!on_progress(report)) {
          cancelled = true;
          context.TryCancel();
        }
      } else if (message.has_done()) {
        const auto& d = message.done();
        out.outcome = EnumTail(v1::ExecutionOutcome_Name(d.outcome()), "EXECUTION_OUTCOME_");
        out.reached = d.outcome() == v1::EXECUTION_OUTCOME_REACHED;
        out.message = d.message();
        auto est = PoseOf(d.t_map_base_estimated(), "done.t_map_base_estimated");
        if (!est.ok()) {
          bad = est.error();
        } else {
          out.T_map_base_estimated = *est;
        }
        if (d.has_true_pose()) {
          auto truth = PoseOf(d.t_map_base_true(), "done.t_map_base_true");
          if (truth.ok()) out.T_map_base_true = *truth;
        }
        out.end_error_estimated_m = d.end_error_estimated_m();
        out.end_error_true_m = d.end_error_true_m();
        out.distance_m = d.distance_m();
        out.duration_s = d.duration_s();
        out.wall_s = d.wall_s();
        out.max_cross_track_m = d.max_cross_track_m();
        have_done = true;
      }
    }
    const grpc::Status status = reader->Finish();
    const std::string what = "ExecuteSegment " + std::to_string(segment_index) + " of plan " +
                             std::to_string(plan_id) + " on " + address_;
    // An early stop ends with ABORTED after its ExecutionDone: that is a report, not a failure.
    if (have_done && (status.ok() || status.error_code() == grpc::StatusCode::ABORTED)) {
      if (!bad.ok()) return DataLoss(what + ": " + bad.error().message);
      return out;
    }
    if (cancelled) return FailedPrecondition(what + ": cancelled");
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    return DataLoss(what + ": the stream ended without ExecutionDone");
  }

  Result<RoverStatusReport> GetStatus() override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 30.0));
    v1::RoverStatus s;
    const grpc::Status status = rover_->GetStatus(&context, {}, &s);
    const std::string what = "GetStatus on " + address_;
    if (!status.ok()) return proto::FromGrpcStatus(status, what);
    RoverStatusReport out;
    out.state = FromProto(s.state());
    out.state_reason = s.state_reason();
    out.stamp = proto::FromProto(s.stamp());
    out.estop_latched = s.estop().latched();
    out.estop_by = s.estop().by();
    out.estop_reason = s.estop().reason();
    out.lease_held = s.lease().held();
    out.lease_holder = s.lease().holder();
    out.lease_epoch = s.lease().epoch();
    auto est = PoseOf(s.t_map_base_estimated(), "t_map_base_estimated");
    if (!est.ok()) return DataLoss(what + ": " + est.error().message);
    out.T_map_base_estimated = *est;
    if (s.has_true_pose()) {
      auto truth = PoseOf(s.t_map_base_true(), "t_map_base_true");
      if (!truth.ok()) return DataLoss(what + ": " + truth.error().message);
      out.T_map_base_true = *truth;
    }
    out.position_sigma_m = PositionSigma(s.covariance());
    out.lost = s.lost();
    out.map_version = s.map_version();
    out.current_plan_id = s.current_plan_id();
    out.executing_segment = s.executing_segment();
    out.fault = s.fault();
    out.scans = s.scans();
    out.time_scale = s.time_scale();
    out.odometer_m = s.odometer_m();
    out.caller_name = s.caller().name();
    out.caller_role = EnumTail(v1::Role_Name(s.caller().role()), "ROLE_");
    out.caller_auth = EnumTail(v1::AuthMethod_Name(s.caller().auth_method()), "AUTH_METHOD_");
    out.transport_secure = s.transport_secure();
    out.lockstep = s.clock() == v1::ROVER_CLOCK_LOCKSTEP;
    out.estop_count = s.estop_count();
    out.audit_last_sequence = s.audit_last_sequence();
    const v1::LocalizationHealth& h = s.localization_health();
    out.localization_ok = !s.has_localization_health() || h.ok();
    out.localization_reason = h.reason();
    out.distance_since_fix_m = h.distance_since_fix_m();
    out.fix_position_sigma_m = h.fix_position_sigma_m();
    out.fix_free_axes.assign(h.free_axes().begin(), h.free_axes().end());
    return out;
  }

  Result<LeaseToken> AcquireLease(const std::string& request_id) override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 30.0));
    v1::AcquireLeaseRequest r;
    r.set_request_id(request_id);
    v1::LeaseResponse response;
    const grpc::Status status = rover_->AcquireLease(&context, r, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "AcquireLease on " + address_);
    return LeaseToken{response.lease().lease_id(), response.lease().epoch(), response.timeout_s()};
  }

  Result<LeaseToken> RenewLease(const LeaseToken& lease) override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 10.0));
    v1::RenewLeaseRequest r;
    *r.mutable_lease() = ToProto(lease);
    v1::LeaseResponse response;
    const grpc::Status status = rover_->RenewLease(&context, r, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "RenewLease on " + address_);
    return LeaseToken{response.lease().lease_id(), response.lease().epoch(), response.timeout_s()};
  }

  Status ReturnLease(const std::string& request_id, const LeaseToken& lease) override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 10.0));
    v1::ReturnLeaseRequest r;
    r.set_request_id(request_id);
    *r.mutable_lease() = ToProto(lease);
    v1::ReturnLeaseResponse response;
    const grpc::Status status = rover_->ReturnLease(&context, r, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "ReturnLease on " + address_);
    return Status::Ok();
  }

  Status EmergencyStop(const std::string& request_id, const std::string& reason) override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 10.0));
    v1::EmergencyStopRequest r;
    r.set_request_id(request_id);
    r.set_reason(reason);
    v1::EmergencyStopResponse response;
    const grpc::Status status = rover_->EmergencyStop(&context, r, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "EmergencyStop on " + address_);
    return Status::Ok();
  }

  Status ClearEmergencyStop(const std::string& request_id, const LeaseToken& lease) override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 10.0));
    v1::ClearEmergencyStopRequest r;
    r.set_request_id(request_id);
    *r.mutable_lease() = ToProto(lease);
    v1::ClearEmergencyStopResponse response;
    const grpc::Status status = rover_->ClearEmergencyStop(&context, r, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "ClearEmergencyStop on " + address_);
    return Status::Ok();
  }

  Result<std::unique_ptr<TelemetryStream>> StreamTelemetry(double rate_hz, bool lossless) override {
    auto stream = std::make_unique<GrpcTelemetryStream>(rover_.get(), rate_hz, lossless, address_,
                                                        options_.credentials.token);
    TM_RETURN_IF_ERROR(stream->WaitForFirst(std::chrono::seconds(10)));
    return std::unique_ptr<TelemetryStream>(std::move(stream));
  }

  Result<AuditPageReport> ListAudit(int64_t after_sequence, int32_t max_records) override {
    grpc::ClientContext context;
    Prepare(context, std::min(options_.call_timeout_s, 30.0));
    v1::ListAuditRequest r;
    r.set_after_sequence(after_sequence);
    r.set_max_records(max_records);
    v1::ListAuditResponse response;
    const grpc::Status status = rover_->ListAudit(&context, r, &response);
    if (!status.ok()) return proto::FromGrpcStatus(status, "ListAudit on " + address_);
    AuditPageReport out;
    out.first_kept_sequence = response.first_kept_sequence();
    out.last_sequence = response.last_sequence();
    for (const auto& a : response.records()) {
      AuditEntry e;
      e.sequence = a.sequence();
      e.stamp = proto::FromProto(a.stamp());
      e.unix_ns = a.unix_ns();
      if (a.authenticated()) {
        e.principal = a.principal().name();
        e.role = EnumTail(v1::Role_Name(a.principal().role()), "ROLE_");
        e.auth_method = EnumTail(v1::AuthMethod_Name(a.principal().auth_method()), "AUTH_METHOD_");
      }
      e.peer = a.peer();
      e.method = a.method();
      e.request_id = a.request_id();
      e.request_sha256 = a.request_sha256();
      e.code = a.code();
      e.message = a.message();
      out.records.push_back(std::move(e));
    }
    return out;
  }

 private:
  std::string address_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Mapping::Stub> mapping_;
  std::unique_ptr<v1::Rover::Stub> rover_;
  std::unique_ptr<v1::Localization::Stub> localization_;
  std::unique_ptr<v1::Planning::Stub> planning_;
  std::unique_ptr<v1::Guidance::Stub> guidance_;
  GrpcLinkOptions options_;
};

Result<std::string> ReadPem(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return InvalidArgument(std::string(what) + ": cannot read " + path +
                           " (ground_app certs init DIR writes ca.pem and one pair per identity)");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentials(const LinkCredentials& c) {
  if (!c.tls()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  auto ca = ReadPem(c.ca(), "TLS CA");
  if (!ca.ok()) return ca.error();
  ssl.pem_root_certs = *ca;
  if (!c.cert().empty()) {
    auto cert = ReadPem(c.cert(), "TLS certificate");
    if (!cert.ok()) return cert.error();
    auto key = ReadPem(c.key(), "TLS key");
    if (!key.ok()) return key.error();
    ssl.pem_cert_chain = *cert;
    ssl.pem_private_key = *key;
  }
  return grpc::SslCredentials(ssl);
}

}  // namespace

std::string LinkCredentials::ca() const {
  return !ca_file.empty() ? ca_file : tls_dir.empty() ? "" : tls_dir + "/ca.pem";
}
std::string LinkCredentials::cert() const {
  if (!cert_file.empty()) return cert_file;
  return tls_dir.empty() || identity.empty() ? "" : tls_dir + "/" + identity + ".pem";
}
std::string LinkCredentials::key() const {
  if (!key_file.empty()) return key_file;
  return tls_dir.empty() || identity.empty() ? "" : tls_dir + "/" + identity + ".key";
}

std::string LinkCredentials::Describe() const {
  std::string transport = tls() ? "mTLS" : "no TLS";
  if (!token.empty()) return "bearer token over " + transport;
  if (tls() && !cert().empty()) return "certificate " + cert() + " over mTLS";
  return tls() ? "TLS without a client certificate" : "insecure (no TLS, no credentials)";
}

void CredentialsFromEnvironment(LinkCredentials& c) {
  if (const char* dir = std::getenv("TERRAMESH_TLS_DIR"); c.tls_dir.empty() && dir && *dir) {
    c.tls_dir = dir;
  }
  if (const char* id = std::getenv("TERRAMESH_IDENTITY"); c.identity.empty() && id && *id) {
    c.identity = id;
  }
  if (const char* file = std::getenv("TERRAMESH_TOKEN_FILE"); c.token.empty() && file && *file) {
    std::ifstream in(file);
    std::getline(in, c.token);
  }
}

Result<std::unique_ptr<RoverLink>> ConnectGrpc(const std::string& address,
                                               const GrpcLinkOptions& options) {
  if (address.empty() || address.rfind(':') == std::string::npos) {
    return InvalidArgument("--server: '" + address + "' is not HOST:PORT");
  }
  grpc::ChannelArguments args;
  const int backoff_ms = static_cast<int>(options.max_reconnect_backoff_s * 1000.0);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, std::max(backoff_ms, 100));
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, std::min(std::max(backoff_ms, 100), 1000));
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, std::min(std::max(backoff_ms, 100), 1000));
  auto credentials = ChannelCredentials(options.credentials);
  if (!credentials.ok()) return credentials.error();
  if (!options.credentials.server_name.empty()) {
    args.SetSslTargetNameOverride(options.credentials.server_name);
  }
  auto channel = grpc::CreateCustomChannel(address, *credentials, args);
  auto link = std::unique_ptr<RoverLink>(new GrpcRoverLink(address, std::move(channel), options));
  TM_RETURN_IF_ERROR(link->WaitForConnection(options.connect_timeout_s));
  return link;
}

}  // namespace terramesh::ground
