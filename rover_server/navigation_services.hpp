// terramesh.v1.Localization, Planning and Guidance over the Rover core (docs/api.md). Handlers
// convert, call the core and convert back. Unary calls check their deadline before and after the
// work (the core's searches have no cancellation hook): a result finished after it is discarded.
// ExecuteSegment streams progress from the control loop's execution and stops the rover when its
// own call is cancelled or passes its deadline.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "rover_server/call_gate.hpp"
#include "rover_server/rover.hpp"
#include "terramesh/v1/guidance.grpc.pb.h"
#include "terramesh/v1/localization.grpc.pb.h"
#include "terramesh/v1/planning.grpc.pb.h"

namespace terramesh::rover {

class LocalizationService final : public v1::Localization::Service {
 public:
  explicit LocalizationService(CallGate& gate) : gate_(gate), rover_(gate.rover()) {}
  grpc::Status Localize(grpc::ServerContext* context, const v1::LocalizeRequest* request,
                        v1::LocalizeResponse* response) override;
  grpc::Status GlobalLocalize(grpc::ServerContext* context,
                              const v1::GlobalLocalizeRequest* request,
                              v1::LocalizeResponse* response) override;
  grpc::Status GetPose(grpc::ServerContext* context, const v1::GetPoseRequest* request,
                       v1::PoseEstimate* response) override;

 private:
  CallGate& gate_;
  Rover& rover_;
};

class PlanningService final : public v1::Planning::Service {
 public:
  explicit PlanningService(CallGate& gate) : gate_(gate), rover_(gate.rover()) {}
  grpc::Status ListCostFunctions(grpc::ServerContext* context,
                                 const v1::ListCostFunctionsRequest* request,
                                 v1::ListCostFunctionsResponse* response) override;
  grpc::Status PlanPath(grpc::ServerContext* context, const v1::PlanPathRequest* request,
                        v1::Plan* response) override;
  grpc::Status GetPlan(grpc::ServerContext* context, const v1::GetPlanRequest* request,
                       v1::Plan* response) override;

 private:
  CallGate& gate_;
  Rover& rover_;
};

class GuidanceService final : public v1::Guidance::Service {
 public:
  explicit GuidanceService(CallGate& gate) : gate_(gate), rover_(gate.rover()) {}
  grpc::Status ApproveSegment(grpc::ServerContext* context,
                              const v1::ApproveSegmentRequest* request,
                              v1::ApproveSegmentResponse* response) override;
  grpc::Status RejectSegment(grpc::ServerContext* context, const v1::RejectSegmentRequest* request,
                             v1::RejectSegmentResponse* response) override;
  grpc::Status ExecuteSegment(grpc::ServerContext* context,
                              const v1::ExecuteSegmentRequest* request,
                              grpc::ServerWriter<v1::ExecuteSegmentResponse>* writer) override;
  grpc::Status CancelExecution(grpc::ServerContext* context,
                               const v1::CancelExecutionRequest* request,
                               v1::CancelExecutionResponse* response) override;

 private:
  grpc::Status RunExecute(const Call& call, grpc::ServerContext* context,
                          const v1::ExecuteSegmentRequest* request,
                          grpc::ServerWriter<v1::ExecuteSegmentResponse>* writer);

  CallGate& gate_;
  Rover& rover_;
  std::mutex mutex_;
  // ExecuteSegment (caller scope, request id) -> its execution (a retry attaches or replays).
  struct KeptExecution {
    std::string digest;
    std::shared_ptr<Execution> execution;
  };
  std::map<std::string, KeptExecution> executions_;
  std::deque<std::string> order_;  // oldest first
};

// The Plan message of a kept plan.
void ToProto(const KeptPlan& plan, v1::Plan* out);

}  // namespace terramesh::rover
