// Who is calling (docs/api.md, "Trust model"): the rover's transport credentials and the
// authentication of each call. With TLS, the rover presents its certificate and asks each client
// for one; a client certificate is accepted when it chains to the team CA, is within its validity
// period and is meant for client authentication; its subject names the principal (CN) and the
// role (OU: observer, operator or supervisor). A caller without a certificate may present a
// bearer token from the rover's token file instead ("authorization: Bearer TOKEN"; the file
// holds the tokens' SHA-256, never the tokens). Without TLS (loopback, or --insecure) a caller
// with no token is the configured insecure principal. The CA, the rover's own certificate and the
// token file are reloaded when they change, without a restart.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_context.h>

#include "common/api/identity.hpp"
#include "common/core/error.hpp"
#include "rover_server/auth_config.hpp"

namespace terramesh::rover {

// SHA-256 of the bytes as 64 lower-case hex digits.
std::string Sha256Hex(std::string_view bytes);

class Authenticator {
 public:
  static Result<std::unique_ptr<Authenticator>> Create(const AuthConfig& config);
  ~Authenticator();

  // The server credentials for AddListeningPort (TLS or insecure).
  std::shared_ptr<grpc::ServerCredentials> ServerCredentials() const;
  bool secure() const;

  // The caller of this call, or Unauthenticated naming what was wrong ("no client certificate
  // and no bearer token", "certificate CN=eve: unable to get local issuer certificate",
  // "certificate CN=bob: certificate has expired", "bearer token: not in the rover's token
  // file").
  Result<api::Principal> Authenticate(const grpc::ServerContext& context);

 private:
  struct Impl;
  explicit Authenticator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramesh::rover
