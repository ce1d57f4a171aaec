#include "ground_app/importer/bag_common.hpp"

#include <fstream>
#include <sstream>

namespace terramesh::importer {

std::string RoleOfType(std::string_view type) {
  std::string t(type);
  if (const size_t p = t.find("/msg/"); p != std::string::npos) t.erase(p, 4);
  if (t == "sensor_msgs/Imu") return "imu";
  if (t == "sensor_msgs/MagneticField") return "magnetometer";
  if (t == "sensor_msgs/NavSatFix") return "gps";
  if (t == "nav_msgs/Odometry") return "wheel_odometry";
  if (t == "geometry_msgs/TwistStamped") return "twist";
  if (t == "tf2_msgs/TFMessage" || t == "tf/tfMessage") return "tf";
  if (t == "sensor_msgs/PointCloud2") return "point_cloud";
  return "";
}

Result<RobotLog> ReadBag(const std::filesystem::path& path, const BagReadOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return ReadRos2Bag(path, options);
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path.string() + ": no such file");
  char magic[16] = {};
  in.read(magic, sizeof magic);
  const std::string head(magic, static_cast<size_t>(in.gcount()));
  if (head.rfind("#ROSBAG V2.0", 0) == 0) return ReadRos1Bag(path, options);
  if (head.rfind("SQLite format 3", 0) == 0) return ReadRos2Bag(path, options);
  if (head.rfind("#ROSBAG V", 0) == 0) {
    return InvalidArgument(path.string() + ": ROS bag version '" + head.substr(0, 12) +
                           "' is not read (only V2.0)");
  }
  return InvalidArgument(path.string() +
                         ": not a ROS bag (neither '#ROSBAG V2.0' nor an SQLite .db3)");
}

namespace internal {

TopicRoles::TopicRoles(const std::vector<std::pair<std::string, std::string>>& topics,
                       const BagReadOptions& options) {
  std::map<std::string, std::string> type_of;
  for (const auto& [name, type] : topics) type_of[name] = type;
  // Roles asked for by name.
  std::set<std::string> assigned_roles;
  for (const auto& [role, list] : options.topics) {
    std::stringstream ss(list);
    std::string topic;
    while (std::getline(ss, topic, ',')) {
      if (topic.empty()) continue;
      const auto it = type_of.find(topic);
      const bool tf_role = role == "tf" || role == "tf_static";
      if (it == type_of.end()) {
        // /tf and /tf_static are optional: most bags have neither.
        if (!tf_role && status_.ok()) {
          std::string names;
          for (const auto& [n, t] : type_of)
            names += (names.empty() ? "" : ", ") + n + " (" + t + ")";
          status_ = NotFound("topic '" + topic + "' (role " + role +
                             ") is not in the bag; it has: " + names);
        }
        continue;
      }
      const std::string want = RoleOfType(it->second);
      if (want != role && !(tf_role && want == "tf") &&
          !(role == "wheel_odometry" && want == "twist")) {
        if (status_.ok()) {
          status_ = InvalidArgument("topic '" + topic + "' has type " + it->second +
                                    ", which cannot play the role " + role);
        }
        continue;
      }
      role_of_topic_[topic] = role;
      assigned_roles.insert(role);
    }
  }
  // Roles not asked for: the only topic of that type.
  std::map<std::string, std::vector<std::string>> by_role;
  for (const auto& [name, type] : topics) {
    std::string role = RoleOfType(type);
    if (role == "tf" && name == "/tf_static") role = "tf_static";
    if (!role.empty() && role_of_topic_.count(name) == 0) by_role[role].push_back(name);
  }
  for (const auto& [role, names] : by_role) {
    if (assigned_roles.count(role) != 0) continue;
    if (names.size() == 1 || role == "point_cloud") {
      for (const std::string& n : names) role_of_topic_[n] = role;
    }
  }
}

const std::string& TopicRoles::RoleOf(const std::string& topic) const {
  const auto it = role_of_topic_.find(topic);
  return it == role_of_topic_.end() ? none_ : it->second;
}

LogTopic& TopicStats::For(const std::string& topic, const std::string& type,
                          const std::string& role) {
  LogTopic& t = topics_[topic];
  if (t.topic.empty()) {
    t.topic = topic;
    t.message_type = type;
    t.role = role;
  }
  return t;
}

void TopicStats::Stamp(LogTopic& t, int64_t stamp_ns, const std::string& frame_id) {
  bool& has = has_last_[t.topic];
  if (!has) {
    t.first_stamp_ns = stamp_ns;
  } else if (stamp_ns <= t.last_stamp_ns) {
    ++t.non_monotone_stamps;
  }
  if (!has || stamp_ns > t.last_stamp_ns) t.last_stamp_ns = stamp_ns;
  has = true;
  std::set<std::string>& frames = frames_[t.topic];
  if (frames.size() < 16) frames.insert(frame_id);
}

std::vector<LogTopic> TopicStats::Take() {
  std::vector<LogTopic> out;
  for (auto& [name, t] : topics_) {
    const auto& frames = frames_[name];
    t.frame_ids.assign(frames.begin(), frames.end());
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace internal
}  // namespace terramesh::importer
