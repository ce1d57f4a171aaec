# An outside gRPC client: Debian's /usr/bin/python3 with python3-grpcio and python3-grpc-tools
# generates stubs from proto/ and talks to a real rover_server (DEBIAN-NOTES.md, Python).
include_guard(GLOBAL)
add_test(NAME python_mapping_client
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mapping_client_test.py
          --proto-dir ${PROJECT_SOURCE_DIR}/proto
          --health-proto-dir ${CMAKE_CURRENT_SOURCE_DIR}
          --rover-server $<TARGET_FILE:rover_server>)
set_tests_properties(python_mapping_client PROPERTIES LABELS integration TIMEOUT 300)

add_test(NAME python_navigation_client
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/navigation_client_test.py
          --proto-dir ${PROJECT_SOURCE_DIR}/proto
          --health-proto-dir ${CMAKE_CURRENT_SOURCE_DIR}
          --rover-server $<TARGET_FILE:rover_server>
          --ground-app $<TARGET_FILE:ground_app>)
set_tests_properties(python_navigation_client PROPERTIES LABELS integration TIMEOUT 300)

# The outside client's localisation case: the same scan on 30 fresh servers, every fix applied.
add_test(NAME python_localize_repeat_client
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/localize_repeat_client_test.py
          --proto-dir ${PROJECT_SOURCE_DIR}/proto
          --rover-server $<TARGET_FILE:rover_server>)
set_tests_properties(python_localize_repeat_client PROPERTIES LABELS integration TIMEOUT 900)
