tm_add_gtest(estimation_test SOURCES estimation_test.cpp imu_log_test.cpp DEPS tm_estimation LABELS unit)
tm_add_gtest(estimation_nees_test SOURCES nees_test.cpp DEPS tm_estimation tm_sim_motion LABELS unit)
tm_add_gtest(estimation_broad_test SOURCES broad_test.cpp DEPS tm_estimation LABELS unit data)
tm_add_gtest(estimation_robot_test SOURCES robot_config_test.cpp trajectory_eval_test.cpp
             DEPS tm_estimation LABELS unit)
target_compile_definitions(estimation_robot_test PRIVATE
  TERRAMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
