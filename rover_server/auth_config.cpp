#include "rover_server/auth_config.hpp"

#include <arpa/inet.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "common/core/text.hpp"

namespace terramesh::rover {
namespace {

std::string HostOf(const std::string& listen) {
  const auto colon = listen.rfind(':');
  std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host;
}

}  // namespace

std::string AuthConfig::ca_file() const {
  return !tls_ca_file.empty() ? tls_ca_file : tls_dir.empty() ? "" : tls_dir + "/ca.pem";
}
std::string AuthConfig::cert_file() const {
  return !tls_cert_file.empty() ? tls_cert_file : tls_dir.empty() ? "" : tls_dir + "/rover.pem";
}
std::string AuthConfig::key_file() const {
  return !tls_key_file.empty() ? tls_key_file : tls_dir.empty() ? "" : tls_dir + "/rover.key";
}

Status CheckListen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (listen.empty() || colon == std::string::npos) {
    return InvalidArgument("listen: " + Quote(listen) + " is not HOST:PORT");
  }
  const std::string port = listen.substr(colon + 1);
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stol(port) > 65535) {
    return InvalidArgument("listen: port " + Quote(port) + " in " + Quote(listen) +
                           " is not a number in 0..65535 (0: any free port)");
  }
  return Status::Ok();
}

bool IsLoopbackListen(const std::string& listen) {
  const std::string host = HostOf(listen);
  if (host == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) {
    static const in6_addr kLoopback = IN6ADDR_LOOPBACK_INIT;
    return std::memcmp(&v6, &kLoopback, sizeof v6) == 0;
  }
  return false;  // an empty host, a name, 0.0.0.0 or [::] binds beyond loopback
}

Status AuthConfig::Validate(const std::string& listen) const {
  if (tls()) {
    for (const auto& [field, path] : {std::pair<const char*, std::string>{"tls.ca_file", ca_file()},
                                      {"tls.cert_file", cert_file()},
                                      {"tls.key_file", key_file()}}) {
      if (path.empty() || !std::filesystem::is_regular_file(path)) {
        return InvalidArgument(std::string(field) + ": " + Quote(path) +
                               " is not a file (ground_app certs init DIR writes ca.pem, "
                               "rover.pem and rover.key)");
      }
    }
  } else if (!insecure && !IsLoopbackListen(listen)) {
    return InvalidArgument("listen: " + Quote(listen) +
                           " is not a loopback address and no TLS credentials are given: "
                           "give --tls-dir DIR (ground_app certs init DIR makes one), or "
                           "--insecure to serve every interface without authentication");
  }
  if (!tokens_file.empty() && !std::filesystem::is_regular_file(tokens_file)) {
    return InvalidArgument("tokens_file: " + Quote(tokens_file) + " is not a file");
  }
  TM_RETURN_IF_ERROR(CheckText("insecure_name", insecure_name, kNameLimit));
  if (!std::isfinite(reload_interval_s) || reload_interval_s < 0.1 || reload_interval_s > 3600) {
    return InvalidArgument("tls.reload_interval_s: " + std::to_string(reload_interval_s) +
                           " (expected 0.1 to 3600 s)");
  }
  return Status::Ok();
}

}  // namespace terramesh::rover
