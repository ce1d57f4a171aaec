// A robot's recorded log as plain values (docs/io.md, "Robot logs"): what the bag importer decodes
// from ROS 1 / ROS 2 bags, what the archive stores for a mission of kind "imported", and what the
// estimator reads. Field meanings follow the ROS messages they come from (sensor_msgs, nav_msgs,
// geometry_msgs, tf2_msgs) in SI units; covariances are row-major, as ROS stores them; quaternions
// are Eigen's (w, x, y, z). Stamps are the messages' header stamps in nanoseconds (ROS time: Unix
// time on a real robot, simulation time otherwise); record_ns is when the bag recorded the message.
// No ROS header is needed to use these types.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace terramesh {

using Covariance3 = std::array<double, 9>;
using Covariance6 = std::array<double, 36>;

struct MessageStamp {
  int64_t stamp_ns = 0;   // header stamp
  int64_t record_ns = 0;  // bag record time (0 when the source has none)
  std::string frame_id;
};

// sensor_msgs/Imu. orientation_covariance[0] = −1 means "no orientation" (the ROS convention).
struct ImuMessage {
  MessageStamp header;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // q_world_imu
  Covariance3 orientation_covariance{};
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();  // imu frame
  Covariance3 angular_velocity_covariance{};
  Eigen::Vector3d linear_acceleration_mps2 = Eigen::Vector3d::Zero();  // specific force, imu frame
  Covariance3 linear_acceleration_covariance{};
  bool has_orientation() const { return orientation_covariance[0] != -1.0; }
};

// sensor_msgs/MagneticField.
struct MagneticFieldMessage {
  MessageStamp header;
  Eigen::Vector3d field_t = Eigen::Vector3d::Zero();  // tesla, sensor frame
  Covariance3 field_covariance{};
};

// sensor_msgs/NavSatFix. status: −1 no fix, 0 fix, 1 SBAS, 2 GBAS; covariance in ENU, m².
struct NavSatFixMessage {
  MessageStamp header;
  int32_t status = -1;
  uint32_t service = 0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;  // above the WGS84 ellipsoid
  Covariance3 position_covariance{};
  uint32_t covariance_type = 0;  // 0 unknown, 1 approximated, 2 diagonal known, 3 known
};

// nav_msgs/Odometry: pose of child_frame_id in frame_id; twist in child_frame_id.
struct OdometryMessage {
  MessageStamp header;
  std::string child_frame_id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Covariance6 pose_covariance{};  // (x, y, z, rot x, rot y, rot z)
  Eigen::Vector3d linear_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_radps = Eigen::Vector3d::Zero();
  Covariance6 twist_covariance{};
};

// geometry_msgs/TwistStamped (body speeds in header.frame_id).
struct TwistMessage {
  MessageStamp header;
  Eigen::Vector3d linear_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_radps = Eigen::Vector3d::Zero();
};

// One geometry_msgs/TransformStamped of a tf2_msgs/TFMessage: T_parent_child, parent =
// header.frame_id.
struct TransformMessage {
  MessageStamp header;
  std::string child_frame_id;
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  bool is_static = false;  // from /tf_static (a mounting)
};

// sensor_msgs/PointCloud2 decoded: the points (x, y, z fields; NaN points dropped unless keep_nan)
// in header.frame_id at header.stamp, with intensity when the cloud has that field.
struct StampedCloud {
  MessageStamp header;
  std::string topic;
  uint32_t height = 0;
  uint32_t width = 0;
  std::vector<Eigen::Vector3d> points_m;
  std::vector<float> intensity;  // empty, or one per point
  int64_t dropped_non_finite = 0;
};

// One topic of the source bag, read or skipped.
struct LogTopic {
  std::string topic;
  std::string message_type;  // ROS name, e.g. "sensor_msgs/Imu" (ROS 2: "sensor_msgs/msg/Imu")
  std::string role;          // imu, magnetometer, gps, wheel_odometry, twist, tf, tf_static,
                             // point_cloud; "" when the topic was not imported
  int64_t messages = 0;      // in the bag
  int64_t imported = 0;      // decoded into the log
  int64_t first_stamp_ns = 0;
  int64_t last_stamp_ns = 0;
  int64_t non_monotone_stamps = 0;  // header stamps not after the previous one
  std::vector<std::string> frame_ids;
  int64_t bytes = 0;  // serialised payload bytes read
};

struct RobotLog {
  std::string source;  // the bag's file name
  std::string format;  // "ros1" or "ros2"
  std::vector<LogTopic> topics;
  std::vector<ImuMessage> imu;
  std::vector<MagneticFieldMessage> magnetometer;
  std::vector<NavSatFixMessage> gps;
  std::vector<OdometryMessage> wheel_odometry;
  std::vector<TwistMessage> twist;
  std::vector<TransformMessage> transforms;  // /tf and /tf_static
  std::vector<StampedCloud> clouds;
};

}  // namespace terramesh
