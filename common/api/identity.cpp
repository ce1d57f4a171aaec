#include "common/api/identity.hpp"

#include "common/core/text.hpp"

namespace terramesh::api {

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kObserver:
      return "observer";
    case Role::kOperator:
      return "operator";
    case Role::kSupervisor:
      return "supervisor";
  }
  return "unknown";
}

Result<Role> ParseRole(std::string_view text) {
  for (Role r : {Role::kObserver, Role::kOperator, Role::kSupervisor}) {
    if (text == RoleName(r)) return r;
  }
  return InvalidArgument("role " + Quote(text) + " (expected observer, operator or supervisor)");
}

std::string_view AuthMethodName(AuthMethod method) {
  switch (method) {
    case AuthMethod::kCertificate:
      return "certificate";
    case AuthMethod::kToken:
      return "token";
    case AuthMethod::kInsecure:
      return "insecure";
  }
  return "unknown";
}

}  // namespace terramesh::api
