tm_add_gtest(rover_server_test
  SOURCES config_test.cpp rover_test.cpp
  DEPS tm_rover_server tm_ground_link tm_proto_convert
  LABELS unit)

# The rover's own logic and its drivers, without gRPC.
tm_add_gtest(rover_core_test
  SOURCES core_test.cpp
  DEPS tm_rover_core
  LABELS unit)
tm_add_gtest(rover_drivers_test
  SOURCES drivers_test.cpp
  DEPS tm_rover_drivers tm_db tm_io util
  LABELS unit)
tm_add_gtest(rover_cycle_test
  SOURCES rover_cycle_test.cpp
  DEPS tm_rover_server
  LABELS unit)
