# The gRPC services over the rover core (docs/api.md): handlers that check the caller (auth,
# access policy, call gate), convert (proto/convert) and call the core; the server that hosts them.
tm_add_library(tm_rover_service
  SOURCES access_policy.cpp auth_config.cpp service_util.cpp rover_service.cpp mapping_service.cpp
          navigation_services.cpp server.cpp auth.cpp call_gate.cpp
  DEPS tm_rover_core tm_proto_convert terramesh_proto gRPC::grpc++
  PRIVATE_DEPS gRPC::grpc++_reflection OpenSSL::Crypto yaml-cpp spdlog::spdlog)
