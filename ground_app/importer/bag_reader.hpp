// Reading what robots record (docs/io.md, "Robot logs"): ROS 1 bags (rosbag's storage library) and
// ROS 2 bags (.db3: SQLite with CDR payloads) decoded into a RobotLog of plain values. This target
// (tm_bag_import) is the only one that includes ROS headers (tests/architecture/check_layers.py);
// nothing ROS crosses this header. Every topic of the bag is counted; the topics of the roles asked
// for are decoded: sensor_msgs/Imu, MagneticField, NavSatFix, PointCloud2, nav_msgs/Odometry,
// geometry_msgs/TwistStamped, tf2_msgs/TFMessage (/tf and /tf_static). A role without a topic
// takes the bag's only topic of that role's type, when there is exactly one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"

namespace terramesh::importer {

struct BagReadOptions {
  // role -> topic (RobotConfig::topics). point_cloud may list several topics, comma-separated.
  std::map<std::string, std::string> topics;
  bool read_clouds = true;
  int64_t max_cloud_points_total = 200'000'000;  // refuse a log whose clouds hold more
};

// The role a message type plays ("" for none): "sensor_msgs/Imu" (or ROS 2's
// "sensor_msgs/msg/Imu") -> "imu", ...; TFMessage -> "tf" (the caller tells /tf_static apart).
std::string RoleOfType(std::string_view message_type);

// ROS 1 when the file starts with "#ROSBAG V2.0", ROS 2 when it is an SQLite file or a folder with
// a .db3 in it; anything else is InvalidArgument naming the file.
Result<RobotLog> ReadBag(const std::filesystem::path& path, const BagReadOptions& options = {});
Result<RobotLog> ReadRos1Bag(const std::filesystem::path& path, const BagReadOptions& options = {});
Result<RobotLog> ReadRos2Bag(const std::filesystem::path& path, const BagReadOptions& options = {});

// Writes the log's messages to a ROS 1 bag with rosbag's writer, on the topics of `topics` (role
// -> topic; a role without a topic is not written), each at its record_ns (the stamp when 0).
// For recording simulated drives and for tests.
Status WriteRos1Bag(const std::filesystem::path& path, const RobotLog& log,
                    const std::map<std::string, std::string>& topics);

}  // namespace terramesh::importer
