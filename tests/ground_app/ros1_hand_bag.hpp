// A ROS 1 bag of known contents written with rosbag's own writer API (importer_test). Its own
// translation unit, compiled as C++17: ROS 1's message headers do not compile as C++20.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "common/core/robot_log.hpp"

namespace terramesh::test {

// Every message of `log` on /imu/data, /odom (recorded in order, 25 ms apart from the first IMU
// stamp + 2 ns, whatever its header says), /fix, /mag, /cmd_twist, /tf_static and /points (the
// first cloud: 2 x 3 FLOAT32 x, y, z at 0, 4, 8 and intensity at 16, payload cloud_bytes).
void WriteRos1HandBag(const std::filesystem::path& path, const RobotLog& log,
                      const std::vector<uint8_t>& cloud_bytes);

}  // namespace terramesh::test
