#include "rover_server/access_policy.hpp"

#include "common/core/check.hpp"

namespace terramesh::rover {
namespace {

using api::Role;
constexpr CallKind kReads = CallKind::kRead;
constexpr CallKind kMutates = CallKind::kMutation;

constexpr MethodPolicy kTable[] = {
    // Rover
    {"terramesh.v1.Rover.GetStatus", Role::kObserver, kReads, LeaseRule::kNone},
    {"terramesh.v1.Rover.StreamTelemetry", Role::kObserver, kReads, LeaseRule::kNone},
    // Open to every authenticated principal: anyone who can see the rover may stop it.
    {"terramesh.v1.Rover.EmergencyStop", Role::kObserver, kMutates, LeaseRule::kNone},
    // The holder; an E-stop pressed by someone else needs a supervisor (checked by the rover).
    {"terramesh.v1.Rover.ClearEmergencyStop", Role::kOperator, kMutates, LeaseRule::kHolder},
    // break_existing needs a supervisor (checked by the rover).
    {"terramesh.v1.Rover.AcquireLease", Role::kOperator, kMutates, LeaseRule::kNone},
    {"terramesh.v1.Rover.RenewLease", Role::kOperator, CallKind::kKeepAlive, LeaseRule::kHolder},
    {"terramesh.v1.Rover.ReturnLease", Role::kOperator, kMutates, LeaseRule::kHolder},
    {"terramesh.v1.Rover.ListAudit", Role::kOperator, kReads, LeaseRule::kNone},
    // Mapping
    {"terramesh.v1.Mapping.AcquireScan", Role::kOperator, kMutates, LeaseRule::kHolder},
    {"terramesh.v1.Mapping.GetScan", Role::kObserver, kReads, LeaseRule::kNone},
    {"terramesh.v1.Mapping.BuildMesh", Role::kOperator, kMutates, LeaseRule::kHolder},
    {"terramesh.v1.Mapping.GetMesh", Role::kObserver, kReads, LeaseRule::kNone},
    {"terramesh.v1.Mapping.ListScans", Role::kObserver, kReads, LeaseRule::kNone},
    {"terramesh.v1.Mapping.GetMap", Role::kObserver, kReads, LeaseRule::kNone},
    // Localization
    {"terramesh.v1.Localization.Localize", Role::kOperator, kMutates, LeaseRule::kHolder},
    {"terramesh.v1.Localization.GlobalLocalize", Role::kOperator, kMutates, LeaseRule::kHolder},
    {"terramesh.v1.Localization.GetPose", Role::kObserver, kReads, LeaseRule::kNone},
    // Planning
    {"terramesh.v1.Planning.ListCostFunctions", Role::kObserver, kReads, LeaseRule::kNone},
    {"terramesh.v1.Planning.PlanPath", Role::kOperator, kMutates, LeaseRule::kHolder},
    {"terramesh.v1.Planning.GetPlan", Role::kObserver, kReads, LeaseRule::kNone},
    // Guidance
    {"terramesh.v1.Guidance.ApproveSegment", Role::kOperator, kMutates,
     LeaseRule::kHolderOrSecondApprover},
    {"terramesh.v1.Guidance.RejectSegment", Role::kOperator, kMutates,
     LeaseRule::kHolderOrSecondApprover},
    {"terramesh.v1.Guidance.ExecuteSegment", Role::kOperator, kMutates, LeaseRule::kHolder},
    // A controlled stop: any operator, with or without the lease.
    {"terramesh.v1.Guidance.CancelExecution", Role::kOperator, kMutates, LeaseRule::kNone},
};

}  // namespace

std::span<const MethodPolicy> AccessPolicyTable() { return kTable; }

const MethodPolicy* FindPolicy(std::string_view method) {
  for (const MethodPolicy& p : kTable) {
    if (p.method == method) return &p;
  }
  return nullptr;
}

const MethodPolicy& PolicyFor(std::string_view method) {
  const MethodPolicy* p = FindPolicy(method);
  TM_CHECK(p != nullptr) << "no access policy row for " << method;
  return *p;
}

}  // namespace terramesh::rover
