# The API's plain value types, shared by rover_server and ground_app (no proto, no gRPC).
tm_add_library(tm_api
  SOURCES identity.cpp
  DEPS tm_core)
