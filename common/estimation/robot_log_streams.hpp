// From an imported RobotLog (common/core/robot_log.hpp) to the estimator's SensorStreams, and to
// and from the CSVs `ground_app estimate` and `evaluate` read (docs/estimation.md §6, §8).
// Times: seconds from the log's first IMU header stamp (t0_ns). GPS fixes: the local ENU frame
// (WGS84) about the first fix with status >= 0.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"
#include "common/estimation/imu_log.hpp"
#include "common/estimation/robot_config.hpp"
#include "common/estimation/track_estimator.hpp"

namespace terramesh::estimation {

// WGS84 geodetic (deg, deg, m above the ellipsoid) to ECEF, and to east-north-up about an origin.
Eigen::Vector3d GeodeticToEcef(double lat_deg, double lon_deg, double alt_m);
Eigen::Vector3d GeodeticToEnu(double lat_deg, double lon_deg, double alt_m, double lat0_deg,
                              double lon0_deg, double alt0_m);

// The static transform T_parent_child chained from `from` to `to` through the log's /tf_static
// (either direction), or NotFound naming both frames.
Result<SensorMounting> StaticTransform(const RobotLog& log, const std::string& from,
                                       const std::string& to);
// Replaces every mounting the robot file takes from_tf with the bag's static transform
// base_frame -> the sensor's frame (the IMU's frame_id; for the GPS, the fixes' frame).
Status ResolveMountings(const RobotLog& log, RobotConfig& robot);

struct LogStreams {
  SensorStreams streams;
  int64_t t0_ns = 0;
  bool has_gps_origin = false;
  Eigen::Vector3d gps_origin_lla = Eigen::Vector3d::Zero();  // lat deg, lon deg, alt m
  std::vector<TrackPoint> gps_track;                         // ENU of the antenna
  std::vector<TrackPoint> wheel_odometry;  // the robot's own odometry pose (nav_msgs/Odometry)
  // Messages dropped because their header stamp was not after the previous one's (a driver's
  // duplicate or reordered stamps; the bag's topic statistics count them too).
  int64_t dropped_imu = 0;
  int64_t dropped_wheels = 0;
};

// Selects the IMU, wheel (odometry twist or TwistStamped by the robot file's wheels.source) and
// GPS streams. The IMU must be there. A message whose header stamp is not after the previous one
// of its stream is dropped and counted.
Result<LogStreams> StreamsFromLog(const RobotLog& log, const RobotConfig& robot);

}  // namespace terramesh::estimation
