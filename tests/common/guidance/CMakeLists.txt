tm_add_gtest(guidance_test SOURCES astolfi_test.cpp path_test.cpp path_follower_test.cpp
             DEPS tm_guidance LABELS unit)
tm_add_gtest(guidance_traverse_test SOURCES traverse_test.cpp DEPS tm_guidance_sim LABELS unit)
if(TARGET ground_app)
  find_package(nlohmann_json 3 REQUIRED)
  tm_add_gtest(guidance_cli_test SOURCES guidance_cli_test.cpp
               DEPS tm_test_process nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(guidance_cli_test ground_app)
endif()
if(TARGET tm_sim_ground_world)
  tm_add_gtest(guidance_world_traverse_test SOURCES world_traverse_test.cpp
               DEPS tm_guidance_sim tm_sim_ground_world LABELS unit)
endif()
tm_add_gtest(guidance_robot_sim_test SOURCES robot_sim_test.cpp DEPS tm_guidance_sim LABELS unit)
