tm_add_gtest(planning_test
  SOURCES cost_function_test.cpp graph_test.cpp search_test.cpp locator_test.cpp path_test.cpp
          limits_test.cpp planner_test.cpp grid_planner_test.cpp footprint_test.cpp
          radix_heap_test.cpp
  DEPS tm_planning tm_sim tm_terrain
  LABELS unit)

# ground_app plan as scripts use it (tm_test_process is defined in tests/integration).
if(TARGET ground_app AND EXISTS ${PROJECT_SOURCE_DIR}/tests/integration/child_process.cpp)
  find_package(nlohmann_json 3 REQUIRED)
  tm_add_gtest(planning_cli_test
    SOURCES cli_test.cpp
    DEPS tm_test_process tm_io tm_core nlohmann_json::nlohmann_json
    LABELS integration)
  add_dependencies(planning_cli_test ground_app)
endif()
