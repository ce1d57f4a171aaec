#include "tests/integration/rover_client.hpp"

namespace terramesh::test {

std::chrono::system_clock::time_point DeadlineIn(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(seconds));
}

RoverClient::RoverClient(const std::string& address,
                         std::shared_ptr<grpc::ChannelCredentials> credentials)
    : channel(grpc::CreateChannel(address,
                                  credentials ? credentials : grpc::InsecureChannelCredentials())),
      rover(v1::Rover::NewStub(channel)),
      mapping(v1::Mapping::NewStub(channel)),
      localization(v1::Localization::NewStub(channel)),
      planning(v1::Planning::NewStub(channel)),
      guidance(v1::Guidance::NewStub(channel)) {}

RoverClient::~RoverClient() { StopKeepAlive(); }

grpc::Status RoverClient::AcquireLease(const std::string& holder, v1::LeaseToken* lease) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::AcquireLeaseRequest req;
  req.set_holder(holder);
  req.set_request_id(holder + "-lease-" + std::to_string(std::rand()));
  v1::LeaseResponse resp;
  grpc::Status s = rover->AcquireLease(&ctx, req, &resp);
  if (s.ok()) {
    *lease = resp.lease();
    this->lease = resp.lease();
  }
  return s;
}

void RoverClient::StartKeepAlive(const v1::LeaseToken& lease, double period_s) {
  StopKeepAlive();
  keep_alive_ = true;
  keep_alive_thread_ = std::thread([this, lease, period_s] {
    while (keep_alive_.load()) {
      grpc::ClientContext ctx;
      ctx.set_deadline(DeadlineIn(5));
      v1::RenewLeaseRequest req;
      *req.mutable_lease() = lease;
      v1::LeaseResponse resp;
      if (rover->RenewLease(&ctx, req, &resp).ok()) {
        ++renewals;
      } else {
        ++renewal_failures;
      }
      for (double t = 0; t < period_s && keep_alive_.load(); t += 0.02) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  });
}

void RoverClient::StopKeepAlive() {
  keep_alive_ = false;
  if (keep_alive_thread_.joinable()) keep_alive_thread_.join();
}

grpc::Status RoverClient::Scan(int64_t* scan_id) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(120));
  v1::AcquireScanRequest req;
  *req.mutable_lease() = lease;
  auto reader = mapping->AcquireScan(&ctx, req);
  v1::AcquireScanResponse msg;
  while (reader->Read(&msg)) {
    if (msg.has_done()) *scan_id = msg.done().stats().scan_id();
  }
  return reader->Finish();
}

grpc::Status RoverClient::Mesh(int64_t scan_id, v1::MeshBuilt* built) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(120));
  v1::BuildMeshRequest req;
  req.set_scan_id(scan_id);
  req.set_request_id("mesh-" + std::to_string(scan_id));
  *req.mutable_lease() = lease;
  auto reader = mapping->BuildMesh(&ctx, req);
  v1::BuildMeshResponse msg;
  mesh_stages.clear();
  while (reader->Read(&msg)) {
    if (msg.has_progress()) mesh_stages.push_back(msg.progress().stage());
    if (msg.has_done() && built) *built = msg.done();
  }
  return reader->Finish();
}

grpc::Status RoverClient::Localize(int64_t scan_id, v1::LocalizeResponse* response) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(120));
  v1::LocalizeRequest req;
  req.set_scan_id(scan_id);
  req.set_request_id("localize-" + std::to_string(scan_id));
  *req.mutable_lease() = lease;
  return localization->Localize(&ctx, req, response);
}

grpc::Status RoverClient::Plan(double x, double y, const std::string& cost, v1::Plan* plan,
                               double deadline_s, double segment_min_m, double segment_max_m) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(deadline_s));
  v1::PlanPathRequest req;
  req.set_goal_x_m(x);
  req.set_goal_y_m(y);
  req.set_cost_function(cost);
  req.set_segment_min_length_m(segment_min_m);
  req.set_segment_max_length_m(segment_max_m);
  *req.mutable_lease() = lease;
  return planning->PlanPath(&ctx, req, plan);
}

grpc::Status RoverClient::Approve(const v1::LeaseToken& lease, const v1::Plan& plan, int32_t index,
                                  double valid_for_s, uint64_t hash_xor) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(30));
  v1::ApproveSegmentRequest req;
  *req.mutable_lease() = lease;
  req.set_plan_id(plan.plan_id());
  req.set_segment_index(index);
  req.set_segment_hash(plan.segments(index).hash() ^ hash_xor);
  req.set_operator_name("integration-test");
  req.set_valid_for_s(valid_for_s);
  v1::ApproveSegmentResponse resp;
  return guidance->ApproveSegment(&ctx, req, &resp);
}

grpc::Status RoverClient::Execute(const v1::LeaseToken& lease, const v1::Plan& plan, int32_t index,
                                  v1::ExecutionDone* done,
                                  std::vector<v1::ExecutionProgress>* progress, uint64_t hash_xor,
                                  double deadline_s, bool survey_at_end) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(deadline_s));
  v1::ExecuteSegmentRequest req;
  *req.mutable_lease() = lease;
  req.set_plan_id(plan.plan_id());
  req.set_segment_index(index);
  req.set_segment_hash(plan.segments(index).hash() ^ hash_xor);
  req.set_request_id("exec-" + std::to_string(plan.plan_id()) + "-" + std::to_string(index));
  req.set_progress_rate_hz(10);
  req.set_survey_at_end(survey_at_end);
  auto reader = guidance->ExecuteSegment(&ctx, req);
  v1::ExecuteSegmentResponse msg;
  while (reader->Read(&msg)) {
    if (msg.has_done() && done) *done = msg.done();
    if (msg.has_progress() && progress) progress->push_back(msg.progress());
  }
  return reader->Finish();
}

grpc::Status RoverClient::Status(v1::RoverStatus* status) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(10));
  return rover->GetStatus(&ctx, v1::GetStatusRequest(), status);
}

TelemetryRecorder::TelemetryRecorder(const std::string& address, double rate_hz, int32_t depth,
                                     std::shared_ptr<grpc::ChannelCredentials> credentials)
    : channel_(grpc::CreateChannel(address,
                                   credentials ? credentials : grpc::InsecureChannelCredentials())),
      stub_(v1::Rover::NewStub(channel_)) {
  thread_ = std::thread([this, rate_hz, depth] {
    v1::StreamTelemetryRequest req;
    req.set_rate_hz(rate_hz);
    req.set_queue_depth(depth);
    auto reader = stub_->StreamTelemetry(&context_, req);
    v1::Telemetry t;
    while (reader->Read(&t)) {
      std::lock_guard lock(mutex_);
      samples_.push_back(t);
    }
    grpc::Status s = reader->Finish();
    std::lock_guard lock(mutex_);
    status_ = s;
  });
}

TelemetryRecorder::~TelemetryRecorder() { Stop(); }

void TelemetryRecorder::Stop() {
  context_.TryCancel();
  if (thread_.joinable()) thread_.join();
}

std::vector<v1::Telemetry> TelemetryRecorder::samples() const {
  std::lock_guard lock(mutex_);
  return samples_;
}

grpc::Status TelemetryRecorder::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

}  // namespace terramesh::test
