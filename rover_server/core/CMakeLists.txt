# The rover's own logic (docs/architecture.md, "rover_server"): state machine, lease, approvals
# (plan book), request ids, audit, telemetry fan-out, map, scan store and the control loop. Plain
# C++ over the driver interfaces: no gRPC, no proto, no simulator (tests/architecture).
tm_add_library(tm_rover_core
  SOURCES clock.cpp state_machine.cpp lease.cpp plan_book.cpp request_log.cpp telemetry_hub.cpp
          control_loop.cpp rover_map.cpp rover.cpp audit_log.cpp
  DEPS tm_core tm_api tm_rover_drivers tm_terrain tm_terrain_composite tm_localization
       tm_planning tm_guidance tm_estimation)
