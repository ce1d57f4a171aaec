tm_add_gtest(terrain_test
  SOURCES delaunay_test.cpp shadow_filter_test.cpp shadow_raster_test.cpp decimation_test.cpp
          pipeline_test.cpp
  DEPS tm_terrain)

# On the simulator (and the MarsYard DEM through common/io) once those targets exist.
if(TARGET tm_sim AND TARGET tm_io)
  tm_add_gtest(terrain_sim_test
    SOURCES sim_test.cpp
    DEPS tm_terrain tm_sim tm_io)
  tm_add_gtest(terrain_shadow_sim_test
    SOURCES shadow_sim_test.cpp
    DEPS tm_terrain tm_sim tm_io)
endif()

# ground_app's terrain commands as scripts use them.
# tm_test_process (tests/integration) is defined later in the tree; CMake resolves it at generation.
if(TARGET ground_app AND EXISTS ${PROJECT_SOURCE_DIR}/tests/integration/child_process.cpp)
  find_package(nlohmann_json 3 REQUIRED)
  tm_add_gtest(terrain_cli_test
    SOURCES cli_test.cpp
    DEPS tm_test_process tm_io tm_core nlohmann_json::nlohmann_json
    LABELS integration)
  add_dependencies(terrain_cli_test ground_app)
endif()

# The composite map and DEM -> TIN (planning engineer; tm_terrain_composite).
include(${CMAKE_CURRENT_SOURCE_DIR}/composite_tests.cmake OPTIONAL)
