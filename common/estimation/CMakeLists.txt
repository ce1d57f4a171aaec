# 3D odometry: quaternion gyro integration, the gravity quaternion Kalman filter, compass at stops,
# BROAD error metrics, CSV logs, robot files, the estimator over robot logs and the trajectory
# evaluation (docs/estimation.md). Depends on common/core only (yaml-cpp for robot files).
tm_add_library(tm_estimation
  SOURCES
    quaternion_integration.cpp
    quaternion_kf.cpp
    odometry3d.cpp
    orientation_errors.cpp
    chi_square.cpp
    imu_log.cpp
    log_estimator.cpp
    robot_config.cpp
    track_estimator.cpp
    robot_log_streams.cpp
    trajectory_eval.cpp
  DEPS tm_core Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
