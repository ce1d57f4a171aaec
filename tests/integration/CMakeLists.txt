# Server + client + archive on loopback, with the real binaries (docs/api.md).
add_library(tm_test_process STATIC child_process.cpp)
target_include_directories(tm_test_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tm_test_process PUBLIC tm_test_support)

tm_add_gtest(integration_slice_test
  SOURCES slice_test.cpp
  DEPS tm_test_process tm_ground_link tm_ground_model tm_db tm_sim tm_sim_ground_world tm_core
  LABELS integration)
add_dependencies(integration_slice_test rover_server)

# The Python client test lives in tests/python (registered here until tests/CMakeLists.txt
# lists that folder).
if(NOT TARGET tm_python_client_test_registered)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../python ${CMAKE_CURRENT_BINARY_DIR}/python)
endif()

# The done-when of issue 7: the whole cycle and every refusal against a real rover_server.
add_library(tm_test_rover_client STATIC rover_client.cpp)
target_include_directories(tm_test_rover_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tm_test_rover_client PUBLIC terramesh_proto gRPC::grpc++)
tm_add_gtest(integration_traverse_test
  SOURCES traverse_test.cpp
  DEPS tm_test_process tm_test_rover_client tm_proto_convert tm_io tm_core util
  LABELS integration)
add_dependencies(integration_traverse_test rover_server)

# The trust model over mTLS: roles, credentials, audit, bounds (docs/api.md, "Trust model").
tm_add_gtest(integration_security_test
  SOURCES security_test.cpp
  DEPS tm_test_process tm_test_rover_client tm_rover_server tm_ground_model tm_db tm_core
  LABELS integration)
add_dependencies(integration_security_test rover_server ground_app)
