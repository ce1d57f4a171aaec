# The link to the rover: the RoverLink interface and its gRPC implementation (tm_ground_link), and
# the workflows over it that know no gRPC (tm_ground_mission: the mission runner and the
# traverse picture; its unit tests run it on an in-process fake link).
tm_add_library(tm_ground_link
  SOURCES grpc_rover_link.cpp acquire.cpp lease_keeper.cpp
  DEPS tm_ground_model tm_db tm_core
  PRIVATE_DEPS tm_proto_convert terramesh_proto gRPC::grpc++)

tm_add_library(tm_ground_mission
  SOURCES mission_runner.cpp traverse_picture.cpp
  DEPS tm_ground_model tm_db tm_core
  PRIVATE_DEPS tm_viz)
