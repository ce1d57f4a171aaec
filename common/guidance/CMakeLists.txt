# Astolfi's pose controller, paths and the path follower (docs/guidance.md); core only.
tm_add_library(tm_guidance
  SOURCES astolfi.cpp path.cpp path_follower.cpp
  DEPS tm_core Eigen3::Eigen)

# The closed-loop simulated traverse: rover + sensors (common/sim) + 3D odometry + follower.
tm_add_library(tm_guidance_sim
  SOURCES simulated_traverse.cpp paper_experiments.cpp robot_sim.cpp
  DEPS tm_guidance tm_estimation tm_sim_motion)
