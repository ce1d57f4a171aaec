// ROS 1 bags through Debian's rosbag storage library and the sensor_msgs / nav_msgs /
// geometry_msgs / tf2_msgs C++ message packages (docs/io.md, "ROS 1 bags"). Compiled as C++17:
// ROS 1's generated message headers use std::allocator<void>::rebind, removed in C++20.
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "ground_app/importer/bag_common.hpp"
#include "ground_app/importer/bag_reader.hpp"
#include "ground_app/importer/point_cloud2.hpp"

namespace terramesh::importer {
namespace {

int64_t Nanos(const ros::Time& t) {
  return static_cast<int64_t>(t.sec) * 1'000'000'000 + static_cast<int64_t>(t.nsec);
}

ros::Time RosTime(int64_t ns) {
  ros::Time t;
  t.sec = static_cast<uint32_t>(ns / 1'000'000'000);
  t.nsec = static_cast<uint32_t>(ns % 1'000'000'000);
  return t;
}

MessageStamp Stamp(const std_msgs::Header& h, int64_t record_ns) {
  return MessageStamp{Nanos(h.stamp), record_ns, h.frame_id};
}

template <size_t N>
std::array<double, N> Array(const boost::array<double, N>& a) {
  std::array<double, N> out;
  for (size_t i = 0; i < N; ++i) out[i] = a[i];
  return out;
}
template <size_t N>
void ToBoost(const std::array<double, N>& a, boost::array<double, N>& out) {
  for (size_t i = 0; i < N; ++i) out[i] = a[i];
}

Eigen::Vector3d Vec(const geometry_msgs::Vector3& v) { return {v.x, v.y, v.z}; }
Eigen::Quaterniond Quat(const geometry_msgs::Quaternion& q) { return {q.w, q.x, q.y, q.z}; }
geometry_msgs::Vector3 ToVec(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 out;
  out.x = v.x();
  out.y = v.y();
  out.z = v.z();
  return out;
}
geometry_msgs::Quaternion ToQuat(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion out;
  out.w = q.w();
  out.x = q.x();
  out.y = q.y();
  out.z = q.z();
  return out;
}
std_msgs::Header ToHeader(const MessageStamp& s, uint32_t seq) {
  std_msgs::Header h;
  h.seq = seq;
  h.stamp = RosTime(s.stamp_ns);
  h.frame_id = s.frame_id;
  return h;
}

Error TypeMismatch(const std::filesystem::path& path, const rosbag::MessageInstance& m,
                   const char* expected) {
  return InvalidArgument(path.string() + ": topic '" + m.getTopic() + "' (" + m.getDataType() +
                         ", md5 " + m.getMD5Sum() + ") does not decode as " + expected);
}

// The bag's record structure checked before rosbag sees it (ROS bag format 2.0: after the
// "#ROSBAG V2.0\n" line, records of uint32 header length, header fields (uint32 length,
// "name=value"), uint32 data length, data). rosbag trusts these lengths, a chunk's declared
// uncompressed size and the offsets of its indexes, and allocates and reads by them: a damaged bag
// could ask for gigabytes or read past a buffer. Checked here: every record and header field fits
// its container; an uncompressed chunk's size equals its data and its inner records fit it; a
// compressed chunk declares at most kMaxChunkBytes; every index entry of an uncompressed chunk
// points at one of its records; every chunk-info points at a chunk; the bag header's index
// position at a record.
constexpr uint64_t kMaxChunkBytes = 512ull << 20;

uint64_t Le(const std::string& v) {
  uint64_t x = 0;
  for (size_t i = v.size(); i-- > 0;) x = x << 8 | static_cast<unsigned char>(v[i]);
  return x;
}

// Parses the header fields of a record header; false when malformed.
bool Fields(const char* h, uint64_t n, std::map<std::string, std::string>& out) {
  out.clear();
  for (uint64_t i = 0; i < n;) {
    if (n - i < 4) return false;
    uint32_t flen = 0;
    std::memcpy(&flen, h + i, 4);
    i += 4;
    if (flen > n - i) return false;
    const std::string field(h + i, flen);
    i += flen;
    const size_t eq = field.find('=');
    if (eq == std::string::npos) return false;
    out[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return true;
}

// Walks records in bytes [0, n) of buf, calling on(offset, fields, data offset, data length);
// false when a record does not fit.
template <class F>
bool Records(const char* buf, uint64_t n, F&& on) {
  std::map<std::string, std::string> fields;
  for (uint64_t pos = 0; pos < n;) {
    uint32_t header_len = 0, data_len = 0;
    if (n - pos < 4) return false;
    std::memcpy(&header_len, buf + pos, 4);
    if (header_len > n - pos - 4) return false;
    if (!Fields(buf + pos + 4, header_len, fields)) return false;
    const uint64_t d = pos + 4 + header_len;
    if (n - d < 4) return false;
    std::memcpy(&data_len, buf + d, 4);
    if (data_len > n - d - 4) return false;
    if (!on(pos, fields, d + 4, static_cast<uint64_t>(data_len))) return false;
    pos = d + 4 + data_len;
  }
  return true;
}

Status Prescan(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path.string() + ": no such file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string magic = "#ROSBAG V2.0\n";
  if (bytes.compare(0, magic.size(), magic) != 0) {
    return InvalidArgument(path.string() + ": not a ROS bag version 2.0");
  }
  const char* base = bytes.data() + magic.size();
  const uint64_t n = bytes.size() - magic.size();
  std::set<uint64_t> record_starts, chunk_starts;
  std::set<uint64_t> chunk_inner;  // record offsets inside the last uncompressed chunk
  bool last_chunk_checked = false;
  uint64_t index_pos = 0;
  bool has_index_pos = false;
  std::string problem;
  std::vector<uint64_t> chunk_info_targets;
  const bool ok =
      Records(base, n, [&](uint64_t pos, const auto& fields, uint64_t data, uint64_t data_len) {
        record_starts.insert(pos + magic.size());
        const auto op_it = fields.find("op");
        const char op = op_it != fields.end() && op_it->second.size() == 1 ? op_it->second[0] : 0;
        const auto field = [&](const char* name) {
          const auto it = fields.find(name);
          return it == fields.end() ? std::string() : it->second;
        };
        if (op == 0x03) {
          const std::string ip = field("index_pos");
          has_index_pos = ip.size() == 8;
          index_pos = Le(ip);
        } else if (op == 0x05) {
          chunk_starts.insert(pos + magic.size());
          const std::string size = field("size");
          const std::string compression = field("compression");
          if (size.size() != 4) {
            problem = "a chunk without a 4-byte size";
            return false;
          }
          const uint64_t declared = Le(size);
          chunk_inner.clear();
          last_chunk_checked = compression == "none";
          if (compression == "none") {
            if (declared != data_len) {
              problem = "an uncompressed chunk declaring " + std::to_string(declared) +
                        " bytes for " + std::to_string(data_len);
              return false;
            }
            if (!Records(base + data, data_len, [&](uint64_t p, const auto&, uint64_t, uint64_t) {
                  chunk_inner.insert(p);
                  return true;
                })) {
              problem = "a record inside a chunk runs past it";
              return false;
            }
          } else if (declared > kMaxChunkBytes) {
            problem = "a " + compression + " chunk declaring " + std::to_string(declared) +
                      " bytes (at most " + std::to_string(kMaxChunkBytes) + ")";
            return false;
          }
        } else if (op == 0x04) {
          const uint64_t count = Le(field("count"));
          if (field("ver") != std::string("\1\0\0\0", 4) || field("count").size() != 4 ||
              data_len != count * 12) {
            problem = "an index record whose count does not match its data";
            return false;
          }
          if (last_chunk_checked) {
            for (uint64_t k = 0; k < count; ++k) {
              uint32_t off = 0;
              std::memcpy(&off, base + data + k * 12 + 8, 4);
              if (chunk_inner.count(off) == 0) {
                problem = "an index entry pointing inside no record of its chunk";
                return false;
              }
            }
          }
        } else if (op == 0x06) {
          const std::string cp = field("chunk_pos");
          if (cp.size() != 8) {
            problem = "a chunk info without its chunk position";
            return false;
          }
          chunk_info_targets.push_back(Le(cp));
        }
        return true;
      });
  if (!ok) {
    return InvalidArgument(
        path.string() + ": a damaged bag: " +
        (problem.empty() ? "a record runs past the end of the file (truncated?)" : problem));
  }
  for (const uint64_t target : chunk_info_targets) {
    if (chunk_starts.count(target) == 0) {
      return InvalidArgument(path.string() + ": a damaged bag: a chunk info points at byte " +
                             std::to_string(target) + ", where no chunk starts");
    }
  }
  if (!has_index_pos || record_starts.count(index_pos) == 0) {
    return InvalidArgument(path.string() +
                           ": a damaged bag: its header's index position is not "
                           "a record (an unindexed bag: `rosbag reindex` it)");
  }
  return Status::Ok();
}

Result<RobotLog> Read(const std::filesystem::path& path, const BagReadOptions& options) {
  TM_RETURN_IF_ERROR(Prescan(path));
  rosbag::Bag bag;
  bag.open(path.string(), rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::vector<std::pair<std::string, std::string>> topics;
  std::set<std::string> seen;
  for (const rosbag::ConnectionInfo* c : view.getConnections()) {
    if (seen.insert(c->topic).second) topics.emplace_back(c->topic, c->datatype);
  }
  const internal::TopicRoles roles(topics, options);
  if (Status s = roles.Check(); !s.ok()) {
    return Error{s.error().code, path.string() + ": " + s.error().message};
  }
  RobotLog log;
  log.source = path.filename().string();
  log.format = "ros1";
  internal::TopicStats stats;
  int64_t cloud_points = 0;
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    const std::string& role = roles.RoleOf(topic);
    LogTopic& t = stats.For(topic, m.getDataType(), role);
    ++t.messages;
    t.bytes += m.size();
    if (role.empty()) continue;
    const int64_t record_ns = Nanos(m.getTime());
    if (role == "imu") {
      auto p = m.instantiate<sensor_msgs::Imu>();
      if (!p) return TypeMismatch(path, m, "sensor_msgs/Imu");
      ImuMessage out;
      out.header = Stamp(p->header, record_ns);
      out.orientation = Quat(p->orientation);
      out.orientation_covariance = Array(p->orientation_covariance);
      out.angular_velocity_radps = Vec(p->angular_velocity);
      out.angular_velocity_covariance = Array(p->angular_velocity_covariance);
      out.linear_acceleration_mps2 = Vec(p->linear_acceleration);
      out.linear_acceleration_covariance = Array(p->linear_acceleration_covariance);
      stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
      log.imu.push_back(std::move(out));
    } else if (role == "magnetometer") {
      auto p = m.instantiate<sensor_msgs::MagneticField>();
      if (!p) return TypeMismatch(path, m, "sensor_msgs/MagneticField");
      MagneticFieldMessage out;
      out.header = Stamp(p->header, record_ns);
      out.field_t = Vec(p->magnetic_field);
      out.field_covariance = Array(p->magnetic_field_covariance);
      stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
      log.magnetometer.push_back(std::move(out));
    } else if (role == "gps") {
      auto p = m.instantiate<sensor_msgs::NavSatFix>();
      if (!p) return TypeMismatch(path, m, "sensor_msgs/NavSatFix");
      NavSatFixMessage out;
      out.header = Stamp(p->header, record_ns);
      out.status = p->status.status;
      out.service = p->status.service;
      out.latitude_deg = p->latitude;
      out.longitude_deg = p->longitude;
      out.altitude_m = p->altitude;
      out.position_covariance = Array(p->position_covariance);
      out.covariance_type = p->position_covariance_type;
      stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
      log.gps.push_back(std::move(out));
    } else if (role == "wheel_odometry") {
      auto p = m.instantiate<nav_msgs::Odometry>();
      if (!p) return TypeMismatch(path, m, "nav_msgs/Odometry");
      OdometryMessage out;
      out.header = Stamp(p->header, record_ns);
      out.child_frame_id = p->child_frame_id;
      out.position_m = {p->pose.pose.position.x, p->pose.pose.position.y, p->pose.pose.position.z};
      out.orientation = Quat(p->pose.pose.orientation);
      out.pose_covariance = Array(p->pose.covariance);
      out.linear_mps = Vec(p->twist.twist.linear);
      out.angular_radps = Vec(p->twist.twist.angular);
      out.twist_covariance = Array(p->twist.covariance);
      stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
      log.wheel_odometry.push_back(std::move(out));
    } else if (role == "twist") {
      auto p = m.instantiate<geometry_msgs::TwistStamped>();
      if (!p) return TypeMismatch(path, m, "geometry_msgs/TwistStamped");
      TwistMessage out;
      out.header = Stamp(p->header, record_ns);
      out.linear_mps = Vec(p->twist.linear);
      out.angular_radps = Vec(p->twist.angular);
      stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
      log.twist.push_back(std::move(out));
    } else if (role == "tf" || role == "tf_static") {
      auto p = m.instantiate<tf2_msgs::TFMessage>();
      if (!p) return TypeMismatch(path, m, "tf2_msgs/TFMessage");
      for (const geometry_msgs::TransformStamped& ts : p->transforms) {
        TransformMessage out;
        out.header = Stamp(ts.header, record_ns);
        out.child_frame_id = ts.child_frame_id;
        out.translation_m = Vec(ts.transform.translation);
        out.rotation = Quat(ts.transform.rotation);
        out.is_static = role == "tf_static";
        stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
        log.transforms.push_back(std::move(out));
      }
    } else if (role == "point_cloud") {
      if (!options.read_clouds) continue;
      auto p = m.instantiate<sensor_msgs::PointCloud2>();
      if (!p) return TypeMismatch(path, m, "sensor_msgs/PointCloud2");
      PointCloud2Layout layout;
      layout.height = p->height;
      layout.width = p->width;
      layout.is_bigendian = p->is_bigendian != 0;
      layout.point_step = p->point_step;
      layout.row_step = p->row_step;
      for (const sensor_msgs::PointField& f : p->fields) {
        layout.fields.push_back(PointField{f.name, f.offset, f.datatype, f.count});
      }
      StampedCloud out;
      out.header = Stamp(p->header, record_ns);
      out.topic = topic;
      if (Status s = DecodePointCloud2(layout, p->data.data(), p->data.size(), out); !s.ok()) {
        return InvalidArgument(path.string() + ": topic '" + topic + "' message " +
                               std::to_string(t.messages) + ": " + s.error().message);
      }
      cloud_points += static_cast<int64_t>(out.points_m.size());
      if (cloud_points > options.max_cloud_points_total) {
        return InvalidArgument(path.string() + ": the clouds hold more than " +
                               std::to_string(options.max_cloud_points_total) + " points");
      }
      stats.Stamp(t, out.header.stamp_ns, out.header.frame_id);
      log.clouds.push_back(std::move(out));
    } else {
      continue;
    }
    ++t.imported;
  }
  log.topics = stats.Take();
  return log;
}

}  // namespace

Result<RobotLog> ReadRos1Bag(const std::filesystem::path& path, const BagReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return NotFound(path.string() + ": no such file");
  try {
    return Read(path, options);
  } catch (const std::exception& e) {
    return InvalidArgument(path.string() + ": not a readable ROS 1 bag: " + e.what());
  } catch (...) {
    return InvalidArgument(path.string() + ": not a readable ROS 1 bag");
  }
}

Status WriteRos1Bag(const std::filesystem::path& path, const RobotLog& log,
                    const std::map<std::string, std::string>& topics) {
  const auto topic = [&](const char* role) -> std::string {
    const auto it = topics.find(role);
    return it == topics.end() ? std::string() : it->second;
  };
  const auto when = [](const MessageStamp& s) {
    return RosTime(s.record_ns != 0 ? s.record_ns : s.stamp_ns);
  };
  try {
    rosbag::Bag bag;
    bag.open(path.string(), rosbag::bagmode::Write);
    if (const std::string t = topic("imu"); !t.empty()) {
      uint32_t seq = 0;
      for (const ImuMessage& m : log.imu) {
        sensor_msgs::Imu msg;
        msg.header = ToHeader(m.header, seq++);
        msg.orientation = ToQuat(m.orientation);
        ToBoost(m.orientation_covariance, msg.orientation_covariance);
        msg.angular_velocity = ToVec(m.angular_velocity_radps);
        ToBoost(m.angular_velocity_covariance, msg.angular_velocity_covariance);
        msg.linear_acceleration = ToVec(m.linear_acceleration_mps2);
        ToBoost(m.linear_acceleration_covariance, msg.linear_acceleration_covariance);
        bag.write(t, when(m.header), msg);
      }
    }
    if (const std::string t = topic("wheel_odometry"); !t.empty()) {
      uint32_t seq = 0;
      for (const OdometryMessage& m : log.wheel_odometry) {
        nav_msgs::Odometry msg;
        msg.header = ToHeader(m.header, seq++);
        msg.child_frame_id = m.child_frame_id;
        msg.pose.pose.position.x = m.position_m.x();
        msg.pose.pose.position.y = m.position_m.y();
        msg.pose.pose.position.z = m.position_m.z();
        msg.pose.pose.orientation = ToQuat(m.orientation);
        ToBoost(m.pose_covariance, msg.pose.covariance);
        msg.twist.twist.linear = ToVec(m.linear_mps);
        msg.twist.twist.angular = ToVec(m.angular_radps);
        ToBoost(m.twist_covariance, msg.twist.covariance);
        bag.write(t, when(m.header), msg);
      }
    }
    if (const std::string t = topic("twist"); !t.empty()) {
      uint32_t seq = 0;
      for (const TwistMessage& m : log.twist) {
        geometry_msgs::TwistStamped msg;
        msg.header = ToHeader(m.header, seq++);
        msg.twist.linear = ToVec(m.linear_mps);
        msg.twist.angular = ToVec(m.angular_radps);
        bag.write(t, when(m.header), msg);
      }
    }
    if (const std::string t = topic("magnetometer"); !t.empty()) {
      uint32_t seq = 0;
      for (const MagneticFieldMessage& m : log.magnetometer) {
        sensor_msgs::MagneticField msg;
        msg.header = ToHeader(m.header, seq++);
        msg.magnetic_field = ToVec(m.field_t);
        ToBoost(m.field_covariance, msg.magnetic_field_covariance);
        bag.write(t, when(m.header), msg);
      }
    }
    if (const std::string t = topic("gps"); !t.empty()) {
      uint32_t seq = 0;
      for (const NavSatFixMessage& m : log.gps) {
        sensor_msgs::NavSatFix msg;
        msg.header = ToHeader(m.header, seq++);
        msg.status.status = static_cast<int8_t>(m.status);
        msg.status.service = static_cast<uint16_t>(m.service);
        msg.latitude = m.latitude_deg;
        msg.longitude = m.longitude_deg;
        msg.altitude = m.altitude_m;
        ToBoost(m.position_covariance, msg.position_covariance);
        msg.position_covariance_type = static_cast<uint8_t>(m.covariance_type);
        bag.write(t, when(m.header), msg);
      }
    }
    for (const bool is_static : {false, true}) {
      const std::string t = topic(is_static ? "tf_static" : "tf");
      if (t.empty()) continue;
      uint32_t seq = 0;
      for (const TransformMessage& m : log.transforms) {
        if (m.is_static != is_static) continue;
        tf2_msgs::TFMessage msg;
        geometry_msgs::TransformStamped ts;
        ts.header = ToHeader(m.header, seq++);
        ts.child_frame_id = m.child_frame_id;
        ts.transform.translation = ToVec(m.translation_m);
        ts.transform.rotation = ToQuat(m.rotation);
        msg.transforms.push_back(ts);
        bag.write(t, when(m.header), msg);
      }
    }
    if (const std::string t = topic("point_cloud"); !t.empty()) {
      uint32_t seq = 0;
      for (const StampedCloud& c : log.clouds) {
        sensor_msgs::PointCloud2 msg;
        msg.header = ToHeader(c.header, seq++);
        msg.height = 1;
        msg.width = static_cast<uint32_t>(c.points_m.size());
        const bool with_i = c.intensity.size() == c.points_m.size() && !c.points_m.empty();
        const char* names[4] = {"x", "y", "z", "intensity"};
        for (uint32_t k = 0; k < (with_i ? 4u : 3u); ++k) {
          sensor_msgs::PointField f;
          f.name = names[k];
          f.offset = k < 3 ? 8 * k : 24;
          f.datatype = k < 3 ? 8 : 7;  // FLOAT64 xyz (lossless), FLOAT32 intensity
          f.count = 1;
          msg.fields.push_back(f);
        }
        msg.is_bigendian = 0;
        msg.point_step = with_i ? 28 : 24;
        msg.row_step = msg.point_step * msg.width;
        msg.data.resize(static_cast<size_t>(msg.row_step));
        for (size_t i = 0; i < c.points_m.size(); ++i) {
          uint8_t* p = msg.data.data() + i * msg.point_step;
          std::memcpy(p, c.points_m[i].data(), 24);
          if (with_i) std::memcpy(p + 24, &c.intensity[i], 4);
        }
        msg.is_dense = 1;
        bag.write(t, when(c.header), msg);
      }
    }
    bag.close();
  } catch (const std::exception& e) {
    return InvalidArgument(path.string() + ": cannot write the ROS 1 bag: " + e.what());
  }
  return Status::Ok();
}

}  // namespace terramesh::importer
