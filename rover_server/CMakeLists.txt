# The rover side (docs/api.md). Three libraries: tm_rover_drivers (sensors and drive; Asio only
# there), tm_rover_core (the rover's own logic — state machine, lease, approvals, request ids,
# telemetry fan-out, map, control loop and executor — plain C++ with no gRPC, testable alone) and
# tm_rover_server (the gRPC services over the core, so tests run the server in-process). The
# binary only parses flags and waits for a signal.
add_subdirectory(drivers)

tm_add_library(tm_rover_core
  SOURCES clock.cpp state_machine.cpp lease.cpp plan_book.cpp request_log.cpp telemetry_hub.cpp
          control_loop.cpp rover_map.cpp rover.cpp config.cpp sim_rover.cpp audit_log.cpp
          auth_config.cpp access_policy.cpp
  DEPS tm_core tm_api tm_sim tm_sim_motion tm_sim_ground_world tm_rover_drivers tm_proto_convert
       tm_terrain tm_terrain_composite tm_localization tm_planning tm_guidance tm_estimation
       tm_guidance_sim
  PRIVATE_DEPS yaml-cpp tm_io)

tm_add_library(tm_rover_server
  SOURCES service_util.cpp rover_service.cpp mapping_service.cpp navigation_services.cpp
          server.cpp auth.cpp call_gate.cpp
  DEPS tm_rover_core tm_proto_convert terramesh_proto gRPC::grpc++
  PRIVATE_DEPS gRPC::grpc++_reflection OpenSSL::Crypto yaml-cpp spdlog::spdlog)

tm_add_executable(rover_server
  SOURCES main.cpp
  DEPS tm_rover_server CLI11::CLI11 spdlog::spdlog Threads::Threads)
