// Builds and starts the rover's gRPC server: the five services (Rover, Mapping, Localization,
// Planning, Guidance), the standard health service (grpc.health.v1.Health: "" and each service;
// Planning is NOT_SERVING while the rover is lost, Guidance while it is lost, E-stopped or in a
// fault) and server reflection.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <grpcpp/impl/codegen/service_type.h>
#include <grpcpp/server.h>

#include "common/core/error.hpp"
#include "rover_server/auth.hpp"
#include "rover_server/call_gate.hpp"
#include "rover_server/rover.hpp"

namespace terramesh::rover {

struct RunningServer {
  RunningServer() = default;
  RunningServer(RunningServer&& other) noexcept { *this = std::move(other); }
  RunningServer& operator=(RunningServer&& other) noexcept {
    rover = std::exchange(other.rover, nullptr);
    auth = std::move(other.auth);
    gate = std::move(other.gate);
    services = std::move(other.services);
    server = std::move(other.server);
    address = std::move(other.address);
    return *this;
  }
  ~RunningServer();  // detaches the rover's health listener, shuts the server down

  Rover* rover = nullptr;
  std::unique_ptr<Authenticator> auth;
  std::unique_ptr<CallGate> gate;
  std::vector<std::unique_ptr<grpc::Service>> services;
  std::unique_ptr<grpc::Server> server;
  std::string address;  // HOST:PORT actually bound (the chosen port when asked for 0)
};

// Sets each service's health from the rover's state (called on every state change).
void UpdateHealth(grpc::Server& server, const Rover& rover);

// Listens on `listen` (HOST:PORT; port 0 picks a free one) with the credentials of `auth`
// (AuthConfig::Validate first). SO_REUSEPORT is off, so a port in use is an error (naming the
// address and the system's reason) rather than a shared port.
Result<RunningServer> StartServer(const std::string& listen, Rover& rover,
                                  const AuthConfig& auth = {});

// Why binding `listen` fails, from a plain socket: "Address already in use", ... or "".
std::string DiagnoseListen(const std::string& listen);

}  // namespace terramesh::rover
