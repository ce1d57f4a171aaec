find_package(nlohmann_json 3 REQUIRED)
tm_add_gtest(ground_app_cli_test
  SOURCES cli_test.cpp
  DEPS tm_test_process tm_io tm_sim tm_core nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(ground_app_cli_test ground_app rover_server)

tm_add_gtest(ground_app_archive_cli_test
  SOURCES archive_cli_test.cpp
  DEPS tm_test_process tm_db tm_io tm_core nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(ground_app_archive_cli_test ground_app)

tm_add_gtest(ground_app_model_test
  SOURCES mission_file_test.cpp
  DEPS tm_ground_model
  LABELS unit)
target_compile_definitions(ground_app_model_test PRIVATE TERRAMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The mission runner's logic on an in-process fake rover (fake_rover_link.*).
tm_add_gtest(ground_app_mission_runner_test
  SOURCES mission_runner_test.cpp fake_rover_link.cpp
  DEPS tm_ground_mission tm_ground_model tm_db
  LABELS unit)

# mission check|run against a real rover_server: a traverse, refusals, a server restart and a
# runner crash mid-mission.
tm_add_gtest(ground_app_mission_cli_test
  SOURCES mission_cli_test.cpp
  DEPS tm_test_process tm_db tm_core nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(ground_app_mission_cli_test ground_app rover_server)

# rover_server --replay ARCHIVE driven by mission run: the original's scans served again, in order.
tm_add_gtest(ground_app_mission_replay_test
  SOURCES mission_replay_test.cpp
  DEPS tm_test_process tm_db tm_core nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(ground_app_mission_replay_test ground_app rover_server)

# The bag importer (docs/io.md, "Robot logs"): hand-built ROS 1 (rosbag's writer) and ROS 2
# (SQLite + Fast CDR) bags, the Jackal bag, the archive round trip, a simulated bag.
find_package(fastcdr REQUIRED)
tm_add_gtest(importer_test SOURCES importer_test.cpp ros1_hand_bag.cpp
  DEPS tm_bag_import tm_ros1_sdk fastcdr SQLite::SQLite3 tm_db tm_estimation tm_guidance_sim
  LABELS unit data)
target_compile_definitions(importer_test PRIVATE TERRAMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_source_files_properties(ros1_hand_bag.cpp PROPERTIES COMPILE_OPTIONS "-std=gnu++17")
tm_add_gtest(ground_app_robot_cli_test SOURCES robot_cli_test.cpp
  DEPS tm_test_process nlohmann_json::nlohmann_json LABELS integration data)
target_compile_definitions(ground_app_robot_cli_test PRIVATE
  TERRAMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(ground_app_robot_cli_test ground_app)
