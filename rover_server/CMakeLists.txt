# The rover side (docs/architecture.md, "rover_server"; docs/api.md):
#   drivers/  tm_rover_drivers: sensors and drive behind narrow interfaces; simulated ones over
#             common/sim, serial devices over Boost.Asio (the only place Asio is used);
#   core/     tm_rover_core: the rover's own logic over the driver interfaces, no gRPC or proto;
#   service/  tm_rover_service: the gRPC handlers and server over the core;
#   here      tm_rover_server: the configuration and the assembly of a rover from it (simulated
#             world, drivers, core, services), so tests run the whole server in-process; and the
#             binary, which only parses flags and waits for a signal.
add_subdirectory(drivers)
add_subdirectory(core)
add_subdirectory(service)

tm_add_library(tm_rover_server
  SOURCES config.cpp sim_rover.cpp
  DEPS tm_rover_service tm_rover_core tm_rover_drivers tm_sim tm_sim_motion tm_sim_ground_world
       tm_guidance_sim
  PRIVATE_DEPS yaml-cpp tm_io)

tm_add_executable(rover_server
  SOURCES main.cpp
  DEPS tm_rover_server CLI11::CLI11 spdlog::spdlog Threads::Threads)
