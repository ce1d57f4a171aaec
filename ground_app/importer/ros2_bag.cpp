// ROS 2 bags: rosbag2's SQLite storage (a .db3 file, or a bag folder holding metadata.yaml and
// its .db3 files), tables topics(id, name, type, serialization_format, ...) and messages(id,
// topic_id, timestamp, data) with CDR payloads decoded by ros2_cdr.hpp (docs/io.md).
#include <sqlite3.h>

#include <algorithm>
#include <memory>

#include "ground_app/importer/bag_common.hpp"
#include "ground_app/importer/bag_reader.hpp"
#include "ground_app/importer/ros2_cdr.hpp"

namespace terramesh::importer {
namespace {

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StmtCloser {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;
using Stmt = std::unique_ptr<sqlite3_stmt, StmtCloser>;

std::string Text(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
}

struct Topic {
  std::string name, type, format;
};

Status ReadFile(const std::filesystem::path& file, const BagReadOptions& options,
                const std::string& shown, RobotLog& log, internal::TopicStats& stats,
                int64_t& cloud_points) {
  sqlite3* raw = nullptr;
  const std::string uri = "file:" + file.string() + "?mode=ro";
  if (sqlite3_open_v2(uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
      SQLITE_OK) {
    const std::string msg = raw != nullptr ? sqlite3_errmsg(raw) : "out of memory";
    sqlite3_close(raw);
    return InvalidArgument(shown + ": cannot open: " + msg);
  }
  Db db(raw);
  const auto fail = [&](const std::string& what) {
    return InvalidArgument(shown + ": " + what + ": " + sqlite3_errmsg(db.get()) +
                           " (not a rosbag2 SQLite file?)");
  };
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db.get(), "SELECT id, name, type, serialization_format FROM topics", -1,
                         &s, nullptr) != SQLITE_OK) {
    return fail("reading the topics table");
  }
  Stmt topics_stmt(s);
  std::map<int64_t, Topic> topics;
  std::vector<std::pair<std::string, std::string>> names;
  int rc;
  while ((rc = sqlite3_step(topics_stmt.get())) == SQLITE_ROW) {
    Topic t{Text(topics_stmt.get(), 1), Text(topics_stmt.get(), 2), Text(topics_stmt.get(), 3)};
    names.emplace_back(t.name, t.type);
    topics[sqlite3_column_int64(topics_stmt.get(), 0)] = t;
  }
  if (rc != SQLITE_DONE) return fail("reading the topics table");
  const internal::TopicRoles roles(names, options);
  if (Status st = roles.Check(); !st.ok()) {
    return Error{st.error().code, shown + ": " + st.error().message};
  }
  if (sqlite3_prepare_v2(db.get(),
                         "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id",
                         -1, &s, nullptr) != SQLITE_OK) {
    return fail("reading the messages table");
  }
  Stmt msgs(s);
  while ((rc = sqlite3_step(msgs.get())) == SQLITE_ROW) {
    const int64_t topic_id = sqlite3_column_int64(msgs.get(), 0);
    const auto it = topics.find(topic_id);
    if (it == topics.end()) {
      return InvalidArgument(shown + ": a message of unknown topic id " + std::to_string(topic_id));
    }
    const Topic& topic = it->second;
    const std::string& role = roles.RoleOf(topic.name);
    LogTopic& t = stats.For(topic.name, topic.type, role);
    const int64_t record_ns = sqlite3_column_int64(msgs.get(), 1);
    const auto* data = static_cast<const uint8_t*>(sqlite3_column_blob(msgs.get(), 2));
    const int size = sqlite3_column_bytes(msgs.get(), 2);
    ++t.messages;
    t.bytes += size;
    if (role.empty() || (role == "point_cloud" && !options.read_clouds)) continue;
    if (topic.format != "cdr") {
      return InvalidArgument(shown + ": topic '" + topic.name + "' is serialised as '" +
                             topic.format + "' (only cdr is read)");
    }
    const std::span<const uint8_t> bytes(data, static_cast<size_t>(size));
    const auto bad = [&](const Error& e) {
      return InvalidArgument(shown + ": topic '" + topic.name + "' message " +
                             std::to_string(t.messages) + ": " + e.message);
    };
    if (role == "imu") {
      auto m = DecodeCdrImu(bytes);
      if (!m.ok()) return bad(m.error());
      m->header.record_ns = record_ns;
      stats.Stamp(t, m->header.stamp_ns, m->header.frame_id);
      log.imu.push_back(std::move(m).value());
    } else if (role == "magnetometer") {
      auto m = DecodeCdrMagneticField(bytes);
      if (!m.ok()) return bad(m.error());
      m->header.record_ns = record_ns;
      stats.Stamp(t, m->header.stamp_ns, m->header.frame_id);
      log.magnetometer.push_back(std::move(m).value());
    } else if (role == "gps") {
      auto m = DecodeCdrNavSatFix(bytes);
      if (!m.ok()) return bad(m.error());
      m->header.record_ns = record_ns;
      stats.Stamp(t, m->header.stamp_ns, m->header.frame_id);
      log.gps.push_back(std::move(m).value());
    } else if (role == "wheel_odometry") {
      auto m = DecodeCdrOdometry(bytes);
      if (!m.ok()) return bad(m.error());
      m->header.record_ns = record_ns;
      stats.Stamp(t, m->header.stamp_ns, m->header.frame_id);
      log.wheel_odometry.push_back(std::move(m).value());
    } else if (role == "twist") {
      auto m = DecodeCdrTwistStamped(bytes);
      if (!m.ok()) return bad(m.error());
      m->header.record_ns = record_ns;
      stats.Stamp(t, m->header.stamp_ns, m->header.frame_id);
      log.twist.push_back(std::move(m).value());
    } else if (role == "tf" || role == "tf_static") {
      auto m = DecodeCdrTfMessage(bytes);
      if (!m.ok()) return bad(m.error());
      for (TransformMessage& tr : *m) {
        tr.header.record_ns = record_ns;
        tr.is_static = role == "tf_static";
        stats.Stamp(t, tr.header.stamp_ns, tr.header.frame_id);
        log.transforms.push_back(std::move(tr));
      }
    } else if (role == "point_cloud") {
      auto m = DecodeCdrPointCloud2(bytes);
      if (!m.ok()) return bad(m.error());
      m->header.record_ns = record_ns;
      m->topic = topic.name;
      cloud_points += static_cast<int64_t>(m->points_m.size());
      if (cloud_points > options.max_cloud_points_total) {
        return InvalidArgument(shown + ": the clouds hold more than " +
                               std::to_string(options.max_cloud_points_total) + " points");
      }
      stats.Stamp(t, m->header.stamp_ns, m->header.frame_id);
      log.clouds.push_back(std::move(m).value());
    } else {
      continue;
    }
    ++t.imported;
  }
  if (rc != SQLITE_DONE) return fail("reading the messages table");
  return Status::Ok();
}

}  // namespace

Result<RobotLog> ReadRos2Bag(const std::filesystem::path& path, const BagReadOptions& options) {
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(path, ec)) {
    for (const auto& e : std::filesystem::directory_iterator(path, ec)) {
      if (e.path().extension() == ".db3") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) return InvalidArgument(path.string() + ": a folder with no .db3 file");
  } else {
    if (!std::filesystem::exists(path, ec)) return NotFound(path.string() + ": no such file");
    files.push_back(path);
  }
  RobotLog log;
  log.source = path.filename().string();
  log.format = "ros2";
  internal::TopicStats stats;
  int64_t cloud_points = 0;
  for (const auto& f : files) {
    TM_RETURN_IF_ERROR(ReadFile(f, options, f.string(), log, stats, cloud_points));
  }
  log.topics = stats.Take();
  return log;
}

}  // namespace terramesh::importer
