#include "rover_server/server.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>

#include "common/core/text.hpp"
#include "rover_server/mapping_service.hpp"
#include "rover_server/navigation_services.hpp"
#include "rover_server/rover_service.hpp"

namespace terramesh::rover {
namespace {

// Threads of the synchronous server: every telemetry stream and running call holds one.
constexpr int kMaxServerThreads = 256;

}  // namespace

std::string DiagnoseListen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) return "not HOST:PORT";
  std::string host = listen.substr(0, colon);
  const std::string port = listen.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (const int rc =
          getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found);
      rc != 0) {
    return gai_strerror(rc);
  }
  std::string reason;
  for (addrinfo* a = found; a != nullptr && reason.empty(); a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) {
      reason = std::strerror(errno);
      continue;
    }
    if (bind(fd, a->ai_addr, a->ai_addrlen) != 0) reason = std::strerror(errno);
    close(fd);
  }
  freeaddrinfo(found);
  return reason;
}

RunningServer::~RunningServer() {
  if (rover != nullptr) rover->SetHealthListener({});
  if (server) server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
}

void UpdateHealth(grpc::Server& server, const Rover& rover) {
  auto* health = server.GetHealthCheckService();
  if (health == nullptr) return;
  const RoverState state = rover.GetStatus().state;
  const bool lost = rover.lost();
  health->SetServingStatus("", true);
  health->SetServingStatus(v1::Rover::service_full_name(), true);
  health->SetServingStatus(v1::Mapping::service_full_name(), true);
  health->SetServingStatus(v1::Localization::service_full_name(), true);
  health->SetServingStatus(v1::Planning::service_full_name(), rover.has_motion() && !lost);
  health->SetServingStatus(v1::Guidance::service_full_name(), rover.has_motion() && !lost &&
                                                                  state != RoverState::kEStopped &&
                                                                  state != RoverState::kFault);
}

Result<RunningServer> StartServer(const std::string& listen, Rover& rover,
                                  const AuthConfig& auth_config) {
  TM_RETURN_IF_ERROR(CheckListen(listen));
  TM_RETURN_IF_ERROR(auth_config.Validate(listen));
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  RunningServer out;
  auto auth = Authenticator::Create(auth_config);
  if (!auth.ok()) return auth.error();
  out.auth = std::move(auth).value();
  out.gate = std::make_unique<CallGate>(rover, *out.auth);
  out.services.push_back(std::make_unique<RoverService>(*out.gate));
  out.services.push_back(std::make_unique<MappingService>(*out.gate));
  out.services.push_back(std::make_unique<LocalizationService>(*out.gate));
  out.services.push_back(std::make_unique<PlanningService>(*out.gate));
  out.services.push_back(std::make_unique<GuidanceService>(*out.gate));
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT by default: two servers could then share one port silently.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Bounded threads: a flood of calls is refused (RESOURCE_EXHAUSTED), never a thread each.
  grpc::ResourceQuota quota("terramesh-rover");
  quota.SetMaxThreads(kMaxServerThreads);
  builder.SetResourceQuota(quota);
  int port = 0;
  builder.AddListeningPort(listen, out.auth->ServerCredentials(), &port);
  for (auto& service : out.services) builder.RegisterService(service.get());
  out.server = builder.BuildAndStart();
  if (out.server == nullptr || port == 0) {
    if (out.server != nullptr) out.server->Shutdown();
    std::string reason = DiagnoseListen(listen);
    return Unavailable("cannot listen on " + listen + ": " +
                       (reason.empty() ? "gRPC refused the address" : reason));
  }
  UpdateHealth(*out.server, rover);
  out.rover = &rover;
  grpc::Server* server = out.server.get();
  rover.SetHealthListener([server, &rover] { UpdateHealth(*server, rover); });
  out.address = listen.substr(0, listen.rfind(':')) + ":" + std::to_string(port);
  return out;
}

}  // namespace terramesh::rover
