#include "tests/ground_app/ros1_hand_bag.hpp"

#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

namespace terramesh::test {
namespace {

constexpr int64_t kT0 = 1'600'000'000'123'456'789;

ros::Time RosTime(int64_t ns) {
  ros::Time t;
  t.sec = static_cast<uint32_t>(ns / 1'000'000'000);
  t.nsec = static_cast<uint32_t>(ns % 1'000'000'000);
  return t;
}

std_msgs::Header Header(const MessageStamp& s) {
  std_msgs::Header h;
  h.stamp = RosTime(s.stamp_ns);
  h.frame_id = s.frame_id;
  return h;
}

geometry_msgs::Vector3 V(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 o;
  o.x = v.x();
  o.y = v.y();
  o.z = v.z();
  return o;
}
geometry_msgs::Quaternion Q(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion o;
  o.w = q.w();
  o.x = q.x();
  o.y = q.y();
  o.z = q.z();
  return o;
}

}  // namespace

void WriteRos1HandBag(const std::filesystem::path& path, const RobotLog& e,
                      const std::vector<uint8_t>& cloud_bytes) {
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  for (const ImuMessage& m : e.imu) {
    sensor_msgs::Imu msg;
    msg.header = Header(m.header);
    msg.orientation = Q(m.orientation);
    for (int k = 0; k < 9; ++k) {
      msg.orientation_covariance[k] = m.orientation_covariance[k];
      msg.angular_velocity_covariance[k] = m.angular_velocity_covariance[k];
      msg.linear_acceleration_covariance[k] = m.linear_acceleration_covariance[k];
    }
    msg.angular_velocity = V(m.angular_velocity_radps);
    msg.linear_acceleration = V(m.linear_acceleration_mps2);
    bag.write("/imu/data", RosTime(m.header.stamp_ns), msg);
  }
  int i = 0;
  for (const OdometryMessage& m : e.wheel_odometry) {
    nav_msgs::Odometry msg;
    msg.header = Header(m.header);
    msg.child_frame_id = m.child_frame_id;
    msg.pose.pose.position.x = m.position_m.x();
    msg.pose.pose.position.y = m.position_m.y();
    msg.pose.pose.position.z = m.position_m.z();
    msg.pose.pose.orientation = Q(m.orientation);
    for (int k = 0; k < 36; ++k) {
      msg.pose.covariance[k] = m.pose_covariance[k];
      msg.twist.covariance[k] = m.twist_covariance[k];
    }
    msg.twist.twist.linear = V(m.linear_mps);
    msg.twist.twist.angular = V(m.angular_radps);
    // Recorded in order (record time i), whatever the header says.
    bag.write("/odom", RosTime(kT0 + (i++) * 25'000'000LL + 2), msg);
  }
  for (const NavSatFixMessage& m : e.gps) {
    sensor_msgs::NavSatFix msg;
    msg.header = Header(m.header);
    msg.status.status = static_cast<int8_t>(m.status);
    msg.status.service = static_cast<uint16_t>(m.service);
    msg.latitude = m.latitude_deg;
    msg.longitude = m.longitude_deg;
    msg.altitude = m.altitude_m;
    for (int k = 0; k < 9; ++k) msg.position_covariance[k] = m.position_covariance[k];
    msg.position_covariance_type = static_cast<uint8_t>(m.covariance_type);
    bag.write("/fix", RosTime(m.header.stamp_ns), msg);
  }
  for (const MagneticFieldMessage& m : e.magnetometer) {
    sensor_msgs::MagneticField msg;
    msg.header = Header(m.header);
    msg.magnetic_field = V(m.field_t);
    for (int k = 0; k < 9; ++k) msg.magnetic_field_covariance[k] = m.field_covariance[k];
    bag.write("/mag", RosTime(m.header.stamp_ns), msg);
  }
  for (const TwistMessage& m : e.twist) {
    geometry_msgs::TwistStamped msg;
    msg.header = Header(m.header);
    msg.twist.linear = V(m.linear_mps);
    msg.twist.angular = V(m.angular_radps);
    bag.write("/cmd_twist", RosTime(m.header.stamp_ns), msg);
  }
  tf2_msgs::TFMessage tf;
  geometry_msgs::TransformStamped ts;
  ts.header = Header(e.transforms[0].header);
  ts.child_frame_id = e.transforms[0].child_frame_id;
  ts.transform.translation = V(e.transforms[0].translation_m);
  ts.transform.rotation = Q(e.transforms[0].rotation);
  tf.transforms.push_back(ts);
  bag.write("/tf_static", RosTime(kT0), tf);
  sensor_msgs::PointCloud2 pc;
  pc.header = Header(e.clouds[0].header);
  pc.height = 2;
  pc.width = 3;
  const char* names[4] = {"x", "y", "z", "intensity"};
  const uint32_t offsets[4] = {0, 4, 8, 16};
  for (int k = 0; k < 4; ++k) {
    sensor_msgs::PointField f;
    f.name = names[k];
    f.offset = offsets[k];
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    pc.fields.push_back(f);
  }
  pc.is_bigendian = 0;
  pc.point_step = 20;
  pc.row_step = 60;
  pc.data = cloud_bytes;
  pc.is_dense = 0;
  bag.write("/points", RosTime(e.clouds[0].header.stamp_ns), pc);
  bag.close();
}

}  // namespace terramesh::test
