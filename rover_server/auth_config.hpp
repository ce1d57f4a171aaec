// How the rover authenticates its callers (docs/api.md, "Trust model"): plain configuration,
// read from the config file's `security:` section and the command line, validated once.
#pragma once

#include <string>

#include "common/api/identity.hpp"
#include "common/core/error.hpp"

namespace terramesh::rover {

struct AuthConfig {
  // A folder in the layout `ground_app certs init` writes: ca.pem, rover.pem, rover.key.
  std::string tls_dir;
  // Explicit files (override the folder's).
  std::string tls_ca_file, tls_cert_file, tls_key_file;
  // YAML: tokens: [{name: NAME, role: ROLE, sha256: HEX}, ...] (ground_app certs token writes
  // entries).
  std::string tokens_file;
  // Serve without TLS on a non-loopback address (the server says so at every start).
  bool insecure = false;
  // Without TLS, a caller with no token is this principal.
  std::string insecure_name = "local";
  api::Role insecure_role = api::Role::kOperator;
  // How often the certificate files and the token file are checked for changes, seconds.
  double reload_interval_s = 5.0;

  bool tls() const {
    return !tls_dir.empty() || !tls_ca_file.empty() || !tls_cert_file.empty() ||
           !tls_key_file.empty();
  }
  std::string ca_file() const;
  std::string cert_file() const;
  std::string key_file() const;
  // Names the bad field: missing files, a non-TLS listen address that is not loopback without
  // --insecure, a bad insecure principal.
  Status Validate(const std::string& listen) const;
};

// "HOST:PORT" with a port in 0..65535 (0: any free port); InvalidArgument naming the value.
Status CheckListen(const std::string& listen);

// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackListen(const std::string& listen);

}  // namespace terramesh::rover
