find_package(nlohmann_json 3 REQUIRED)
tm_add_library(tm_ground_headless
  SOURCES command_context.cpp json_util.cpp commands.cpp cmd_scan.cpp cmd_archive.cpp
    cmd_certs.cpp link_options.cpp
    cmd_estimate.cpp cmd_reproduce_guidance.cpp cmd_mesh.cpp cmd_reproduce_terrain.cpp
  DEPS tm_ground_model tm_ground_link tm_db tm_sim tm_io CLI11::CLI11 nlohmann_json::nlohmann_json
    tm_estimation tm_guidance_sim tm_viz tm_terrain tm_terrain_viz)
# register (docs/registration.md §CLI)
target_sources(tm_ground_headless PRIVATE cmd_register.cpp)
target_link_libraries(tm_ground_headless PUBLIC tm_registration)
# plan, reproduce planning (docs/planning.md)
target_sources(tm_ground_headless PRIVATE cmd_plan.cpp cmd_reproduce_planning.cpp)
target_link_libraries(tm_ground_headless PUBLIC tm_planning tm_planning_viz tm_terrain_composite)
# import bag, archive export log, estimate --robot, evaluate (docs/operator-guide.md, "Robot logs")
target_sources(tm_ground_headless PRIVATE cmd_import.cpp cmd_evaluate.cpp robot_inputs.cpp)
target_link_libraries(tm_ground_headless PUBLIC tm_bag_import)
# mission check, mission run (docs/operator-guide.md, "Mission files")
target_sources(tm_ground_headless PRIVATE cmd_mission.cpp)
target_link_libraries(tm_ground_headless PUBLIC tm_ground_mission)

tm_add_executable(ground_app
  SOURCES main.cpp
  DEPS tm_ground_headless)
