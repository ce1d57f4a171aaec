# The operator console: its model on an in-process fake rover, the camera and the
# picking against analytic answers, and the real window under Xvfb driven by xdotool against a
# real rover_server.
tm_add_gtest(ui_console_model_test
  SOURCES console_model_test.cpp geometry_test.cpp
    ${PROJECT_SOURCE_DIR}/tests/ground_app/fake_rover_link.cpp
  DEPS tm_ground_console tm_ground_model tm_db tm_core
  LABELS unit)

# The real window: rover_server + ground_app under xvfb-run, driven by xdotool.
if(NOT TERRAMESH_BUILD_GUI)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
tm_add_gtest(ui_window_test
  SOURCES window_test.cpp
  DEPS tm_ground_console tm_ground_link tm_ground_model tm_test_process tm_test_rover_client
    tm_core nlohmann_json::nlohmann_json stb
  LABELS integration)
target_include_directories(ui_window_test SYSTEM PRIVATE /usr/include/stb)
add_dependencies(ui_window_test ground_app rover_server)
