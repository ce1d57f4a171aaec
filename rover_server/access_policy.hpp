// Who may call what (docs/api.md, "Trust model"): one declarative row per RPC of terramesh.v1.
// The gRPC handlers ask this table before they run; a test checks that every method of the
// proto has exactly one row, and over a real server that every role is treated as its row says.
#pragma once

#include <span>
#include <string_view>

#include "common/api/identity.hpp"

namespace terramesh::rover {

// What the call needs besides the role.
enum class LeaseRule {
  kNone,    // no lease (reads, the E-stop, a controlled stop)
  kHolder,  // the current lease token
  // The lease, or, for a plan made under the two-person rule, an operator other than the one
  // who planned it (the second approver holds no lease).
  kHolderOrSecondApprover,
};

// What the call does, which decides what is audited. A refusal for the caller's credentials or
// role is audited whatever the kind.
enum class CallKind {
  kRead,       // changes nothing
  kMutation,   // audited, accepted or refused; its request id is checked and scoped to the caller
  kKeepAlive,  // RenewLease: extends the lease; audited when refused
};

struct MethodPolicy {
  std::string_view method;  // the proto's full name: "terramesh.v1.Rover.GetStatus"
  api::Role role;           // the least role that may call it
  CallKind kind;
  LeaseRule lease;
};

// Every RPC of the API, in the proto's order.
std::span<const MethodPolicy> AccessPolicyTable();

// The row for `method`; TM_CHECK-fails for a method without one (a handler of an RPC that the
// table forgot is a bug, caught by the table's test before it ships).
const MethodPolicy& PolicyFor(std::string_view method);
const MethodPolicy* FindPolicy(std::string_view method);

}  // namespace terramesh::rover
