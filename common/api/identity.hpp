// Who is calling (docs/api.md, "Trust model"): a principal is a name with a role, established by
// the transport (a client certificate, a bearer token, or the insecure loopback default) and
// never by a request field. Plain C++, shared by the rover and the ground station.
#pragma once

#include <string>
#include <string_view>

#include "common/core/error.hpp"

namespace terramesh::api {

// Ordered: each role may do everything the ones below it may.
enum class Role {
  kObserver = 1,    // status, telemetry, maps, plans: read-only
  kOperator = 2,    // the lease, scan, mesh, localise, plan, approve, execute
  kSupervisor = 3,  // everything, plus clearing another's E-stop and breaking a lease
};

std::string_view RoleName(Role role);  // "observer", "operator", "supervisor"
// InvalidArgument naming the text when it is none of the three.
Result<Role> ParseRole(std::string_view text);

// How a principal was established.
enum class AuthMethod {
  kCertificate = 1,  // a client certificate signed by the team CA (mTLS)
  kToken = 2,        // a bearer token from the rover's token file
  kInsecure = 3,     // no credentials: the server runs without TLS (loopback, or --insecure)
};
std::string_view AuthMethodName(AuthMethod method);  // "certificate", "token", "insecure"

struct Principal {
  std::string name;  // at most 64 printable characters (a certificate's CN, a token's name)
  Role role = Role::kObserver;
  AuthMethod method = AuthMethod::kInsecure;
};

inline bool Allows(Role have, Role need) {
  return static_cast<int>(have) >= static_cast<int>(need);
}

}  // namespace terramesh::api
