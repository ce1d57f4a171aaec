// Robots' logs imported from bags (schema version 4, docs/archive.md "Imported logs"): one mission
// of kind 'imported', its topics, one BLOB per decoded stream and one row per point cloud. A stream
// BLOB is a little-endian record array (memcpy: doubles come back bit for bit) preceded by its
// format version; strings are a uint32 length and the bytes.
#include <cstring>
#include <span>

#include "db/archive.hpp"
#include "db/blob_codec.hpp"

namespace terramesh::db {
namespace {

using internal::PointsBytes;
using internal::PointsFromBytes;
using internal::Prefixed;

constexpr uint32_t kStreamFormat = 1;

class Writer {
 public:
  template <class T>
  void Put(const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void Str(const std::string& s) {
    Put(static_cast<uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void Vec(const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) Put(v[k]);
  }
  void Quat(const Eigen::Quaterniond& q) {
    Put(q.w());
    Put(q.x());
    Put(q.y());
    Put(q.z());
  }
  template <size_t N>
  void Arr(const std::array<double, N>& a) {
    for (double v : a) Put(v);
  }
  void Stamp(const MessageStamp& s) {
    Put(s.stamp_ns);
    Put(s.record_ns);
    Str(s.frame_id);
  }
  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

class Reader {
 public:
  Reader(std::span<const unsigned char> bytes, std::string what)
      : bytes_(bytes), what_(std::move(what)) {}
  template <class T>
  bool Get(T& v) {
    if (bytes_.size() - pos_ < sizeof(T)) return Fail();
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool Str(std::string& s) {
    uint32_t n = 0;
    if (!Get(n) || bytes_.size() - pos_ < n) return Fail();
    s.assign(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return true;
  }
  bool Vec(Eigen::Vector3d& v) { return Get(v[0]) && Get(v[1]) && Get(v[2]); }
  bool Quat(Eigen::Quaterniond& q) {
    double w, x, y, z;
    if (!(Get(w) && Get(x) && Get(y) && Get(z))) return false;
    q = Eigen::Quaterniond(w, x, y, z);
    return true;
  }
  template <size_t N>
  bool Arr(std::array<double, N>& a) {
    for (double& v : a) {
      if (!Get(v)) return false;
    }
    return true;
  }
  bool Stamp(MessageStamp& s) { return Get(s.stamp_ns) && Get(s.record_ns) && Str(s.frame_id); }
  bool done() const { return pos_ == bytes_.size(); }
  Error error() const { return DataLoss(what_ + ": truncated or malformed stream"); }

 private:
  bool Fail() {
    pos_ = bytes_.size();
    return false;
  }
  std::span<const unsigned char> bytes_;
  size_t pos_ = 0;
  std::string what_;
};

std::vector<unsigned char> Encode(const RobotLog& log, const std::string& role, int64_t& records) {
  Writer w;
  w.Put(kStreamFormat);
  records = 0;
  if (role == "imu") {
    for (const ImuMessage& m : log.imu) {
      w.Stamp(m.header);
      w.Quat(m.orientation);
      w.Arr(m.orientation_covariance);
      w.Vec(m.angular_velocity_radps);
      w.Arr(m.angular_velocity_covariance);
      w.Vec(m.linear_acceleration_mps2);
      w.Arr(m.linear_acceleration_covariance);
      ++records;
    }
  } else if (role == "magnetometer") {
    for (const MagneticFieldMessage& m : log.magnetometer) {
      w.Stamp(m.header);
      w.Vec(m.field_t);
      w.Arr(m.field_covariance);
      ++records;
    }
  } else if (role == "gps") {
    for (const NavSatFixMessage& m : log.gps) {
      w.Stamp(m.header);
      w.Put(m.status);
      w.Put(m.service);
      w.Put(m.latitude_deg);
      w.Put(m.longitude_deg);
      w.Put(m.altitude_m);
      w.Arr(m.position_covariance);
      w.Put(m.covariance_type);
      ++records;
    }
  } else if (role == "wheel_odometry") {
    for (const OdometryMessage& m : log.wheel_odometry) {
      w.Stamp(m.header);
      w.Str(m.child_frame_id);
      w.Vec(m.position_m);
      w.Quat(m.orientation);
      w.Arr(m.pose_covariance);
      w.Vec(m.linear_mps);
      w.Vec(m.angular_radps);
      w.Arr(m.twist_covariance);
      ++records;
    }
  } else if (role == "twist") {
    for (const TwistMessage& m : log.twist) {
      w.Stamp(m.header);
      w.Vec(m.linear_mps);
      w.Vec(m.angular_radps);
      ++records;
    }
  } else if (role == "transforms") {
    for (const TransformMessage& m : log.transforms) {
      w.Stamp(m.header);
      w.Str(m.child_frame_id);
      w.Vec(m.translation_m);
      w.Quat(m.rotation);
      w.Put(static_cast<uint8_t>(m.is_static ? 1 : 0));
      ++records;
    }
  }
  return std::move(w.bytes());
}

Status Decode(std::span<const unsigned char> bytes, const std::string& role, int64_t records,
              const std::string& what, RobotLog& log) {
  Reader r(bytes, what);
  uint32_t format = 0;
  if (!r.Get(format)) return r.error();
  if (format != kStreamFormat) {
    return DataLoss(what + ": stream format " + std::to_string(format) + " (this build reads " +
                    std::to_string(kStreamFormat) + ")");
  }
  for (int64_t i = 0; i < records; ++i) {
    bool ok = false;
    if (role == "imu") {
      ImuMessage m;
      ok = r.Stamp(m.header) && r.Quat(m.orientation) && r.Arr(m.orientation_covariance) &&
           r.Vec(m.angular_velocity_radps) && r.Arr(m.angular_velocity_covariance) &&
           r.Vec(m.linear_acceleration_mps2) && r.Arr(m.linear_acceleration_covariance);
      log.imu.push_back(std::move(m));
    } else if (role == "magnetometer") {
      MagneticFieldMessage m;
      ok = r.Stamp(m.header) && r.Vec(m.field_t) && r.Arr(m.field_covariance);
      log.magnetometer.push_back(std::move(m));
    } else if (role == "gps") {
      NavSatFixMessage m;
      ok = r.Stamp(m.header) && r.Get(m.status) && r.Get(m.service) && r.Get(m.latitude_deg) &&
           r.Get(m.longitude_deg) && r.Get(m.altitude_m) && r.Arr(m.position_covariance) &&
           r.Get(m.covariance_type);
      log.gps.push_back(std::move(m));
    } else if (role == "wheel_odometry") {
      OdometryMessage m;
      ok = r.Stamp(m.header) && r.Str(m.child_frame_id) && r.Vec(m.position_m) &&
           r.Quat(m.orientation) && r.Arr(m.pose_covariance) && r.Vec(m.linear_mps) &&
           r.Vec(m.angular_radps) && r.Arr(m.twist_covariance);
      log.wheel_odometry.push_back(std::move(m));
    } else if (role == "twist") {
      TwistMessage m;
      ok = r.Stamp(m.header) && r.Vec(m.linear_mps) && r.Vec(m.angular_radps);
      log.twist.push_back(std::move(m));
    } else if (role == "transforms") {
      TransformMessage m;
      uint8_t st = 0;
      ok = r.Stamp(m.header) && r.Str(m.child_frame_id) && r.Vec(m.translation_m) &&
           r.Quat(m.rotation) && r.Get(st);
      m.is_static = st != 0;
      log.transforms.push_back(std::move(m));
    } else {
      return DataLoss(what + ": unknown stream role '" + role + "'");
    }
    if (!ok) return r.error();
  }
  if (!r.done())
    return DataLoss(what + ": " + std::to_string(records) + " records leave bytes unread");
  return Status::Ok();
}

constexpr const char* kStreamRoles[] = {"imu",   "magnetometer", "gps", "wheel_odometry",
                                        "twist", "transforms"};

std::string JoinFrames(const std::vector<std::string>& frames) {
  std::string out;
  for (const std::string& f : frames) out += (out.empty() ? "" : "\n") + f;
  return out;
}

std::vector<std::string> SplitFrames(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  if (text.empty()) return out;
  for (;;) {
    const size_t nl = text.find('\n', start);
    out.push_back(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  return out;
}

}  // namespace

Result<int64_t> Archive::AddImportedLog(const ImportedLogInfo& info, const RobotLog& log) {
  TM_RETURN_IF_ERROR(WritableCurrent("AddImportedLog"));
  if (log.format != "ros1" && log.format != "ros2") {
    return InvalidArgument("archive " + path() + ": imported log format '" + log.format +
                           "' (expected ros1 or ros2)");
  }
  auto tx = Transaction::Begin(db_);
  if (!tx.ok()) return Prefixed(path(), tx.error());
  const auto fail = [&](const Error& e) { return Prefixed(path(), e); };
  auto m = db_.Prepare(
      "INSERT INTO missions (name, mission_file, file_hash, server, started_unix_ns, "
      "ended_unix_ns, status, outcome, uid, kind) VALUES (?, '', '', ?, ?, ?, 'goal_reached', ?, "
      "'', 'imported')");
  if (!m.ok()) return fail(m.error());
  TM_RETURN_IF_ERROR(m->BindText(1, info.name));
  TM_RETURN_IF_ERROR(m->BindText(2, "import:" + log.source));
  TM_RETURN_IF_ERROR(m->BindInt64(3, ToUnixNanos(info.imported_at)));
  TM_RETURN_IF_ERROR(m->BindInt64(4, ToUnixNanos(info.imported_at)));
  TM_RETURN_IF_ERROR(m->BindText(5, "imported from " + log.source + " (" + log.format + ")"));
  if (auto st = m->Step(); !st.ok()) return fail(st.error());
  const int64_t id = db_.LastInsertRowId();

  auto l = db_.Prepare(
      "INSERT INTO imported_logs (mission_id, source, format, source_bytes, robot_name, "
      "robot_file) VALUES (?, ?, ?, ?, ?, ?)");
  if (!l.ok()) return fail(l.error());
  TM_RETURN_IF_ERROR(l->BindInt64(1, id));
  TM_RETURN_IF_ERROR(l->BindText(2, log.source));
  TM_RETURN_IF_ERROR(l->BindText(3, log.format));
  TM_RETURN_IF_ERROR(l->BindInt64(4, info.source_bytes));
  TM_RETURN_IF_ERROR(l->BindText(5, info.robot_name));
  TM_RETURN_IF_ERROR(l->BindText(6, info.robot_file));
  if (auto st = l->Step(); !st.ok()) return fail(st.error());

  auto t = db_.Prepare(
      "INSERT INTO imported_topics (mission_id, topic, message_type, role, messages, imported, "
      "first_stamp_ns, last_stamp_ns, non_monotone_stamps, frame_ids, bytes) VALUES (?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?)");
  if (!t.ok()) return fail(t.error());
  for (const LogTopic& topic : log.topics) {
    TM_RETURN_IF_ERROR(t->Reset());
    TM_RETURN_IF_ERROR(t->BindInt64(1, id));
    TM_RETURN_IF_ERROR(t->BindText(2, topic.topic));
    TM_RETURN_IF_ERROR(t->BindText(3, topic.message_type));
    TM_RETURN_IF_ERROR(t->BindText(4, topic.role));
    TM_RETURN_IF_ERROR(t->BindInt64(5, topic.messages));
    TM_RETURN_IF_ERROR(t->BindInt64(6, topic.imported));
    TM_RETURN_IF_ERROR(t->BindInt64(7, topic.first_stamp_ns));
    TM_RETURN_IF_ERROR(t->BindInt64(8, topic.last_stamp_ns));
    TM_RETURN_IF_ERROR(t->BindInt64(9, topic.non_monotone_stamps));
    TM_RETURN_IF_ERROR(t->BindText(10, JoinFrames(topic.frame_ids)));
    TM_RETURN_IF_ERROR(t->BindInt64(11, topic.bytes));
    if (auto st = t->Step(); !st.ok()) return fail(st.error());
  }

  auto s = db_.Prepare(
      "INSERT INTO imported_streams (mission_id, role, records, data) VALUES (?, ?, ?, ?)");
  if (!s.ok()) return fail(s.error());
  for (const char* role : kStreamRoles) {
    int64_t records = 0;
    const std::vector<unsigned char> bytes = Encode(log, role, records);
    if (records == 0) continue;
    TM_RETURN_IF_ERROR(s->Reset());
    TM_RETURN_IF_ERROR(s->BindInt64(1, id));
    TM_RETURN_IF_ERROR(s->BindText(2, role));
    TM_RETURN_IF_ERROR(s->BindInt64(3, records));
    TM_RETURN_IF_ERROR(s->BindBlob(4, bytes));
    if (auto st = s->Step(); !st.ok()) return fail(st.error());
  }

  auto c = db_.Prepare(
      "INSERT INTO imported_clouds (mission_id, topic, stamp_ns, record_ns, frame_id, height, "
      "width, dropped_non_finite, points, intensity) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!c.ok()) return fail(c.error());
  for (const StampedCloud& cloud : log.clouds) {
    TM_RETURN_IF_ERROR(c->Reset());
    TM_RETURN_IF_ERROR(c->BindInt64(1, id));
    TM_RETURN_IF_ERROR(c->BindText(2, cloud.topic));
    TM_RETURN_IF_ERROR(c->BindInt64(3, cloud.header.stamp_ns));
    TM_RETURN_IF_ERROR(c->BindInt64(4, cloud.header.record_ns));
    TM_RETURN_IF_ERROR(c->BindText(5, cloud.header.frame_id));
    TM_RETURN_IF_ERROR(c->BindInt64(6, cloud.height));
    TM_RETURN_IF_ERROR(c->BindInt64(7, cloud.width));
    TM_RETURN_IF_ERROR(c->BindInt64(8, cloud.dropped_non_finite));
    TM_RETURN_IF_ERROR(c->BindBlob(9, PointsBytes(cloud.points_m)));
    if (cloud.intensity.empty()) {
      TM_RETURN_IF_ERROR(c->BindNull(10));
    } else {
      TM_RETURN_IF_ERROR(
          c->BindBlob(10, internal::ToBytes(cloud.intensity.data(), cloud.intensity.size())));
    }
    if (auto st = c->Step(); !st.ok()) return fail(st.error());
  }
  if (Status done = tx->Commit(); !done.ok()) return fail(done.error());
  return id;
}

Result<ImportedLogInfo> Archive::GetImportedLogInfo(int64_t mission_id) {
  auto s = db_.Prepare(
      "SELECT l.source, l.format, l.source_bytes, l.robot_name, l.robot_file, m.name, "
      "m.started_unix_ns FROM imported_logs l JOIN missions m ON m.id = l.mission_id WHERE "
      "l.mission_id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  auto row = s->Step();
  if (!row.ok()) return Prefixed(path(), row.error());
  if (!*row) {
    return NotFound("archive " + path() + ": mission " + std::to_string(mission_id) +
                    " is not an imported log");
  }
  ImportedLogInfo info;
  info.mission_id = mission_id;
  info.source = s->ColumnText(0);
  info.format = s->ColumnText(1);
  info.source_bytes = s->ColumnInt64(2);
  info.robot_name = s->ColumnText(3);
  info.robot_file = s->ColumnText(4);
  info.name = s->ColumnText(5);
  info.imported_at = FromUnixNanos(s->ColumnInt64(6));
  return info;
}

Result<RobotLog> Archive::LoadImportedLog(int64_t mission_id, bool with_clouds) {
  auto info = GetImportedLogInfo(mission_id);
  if (!info.ok()) return info.error();
  RobotLog log;
  log.source = info->source;
  log.format = info->format;
  const std::string what = "archive " + path() + ": imported log " + std::to_string(mission_id);
  auto t = db_.Prepare(
      "SELECT topic, message_type, role, messages, imported, first_stamp_ns, last_stamp_ns, "
      "non_monotone_stamps, frame_ids, bytes FROM imported_topics WHERE mission_id = ? ORDER BY "
      "topic");
  if (!t.ok()) return Prefixed(path(), t.error());
  TM_RETURN_IF_ERROR(t->BindInt64(1, mission_id));
  for (;;) {
    auto row = t->Step();
    if (!row.ok()) return Prefixed(path(), row.error());
    if (!*row) break;
    LogTopic topic;
    topic.topic = t->ColumnText(0);
    topic.message_type = t->ColumnText(1);
    topic.role = t->ColumnText(2);
    topic.messages = t->ColumnInt64(3);
    topic.imported = t->ColumnInt64(4);
    topic.first_stamp_ns = t->ColumnInt64(5);
    topic.last_stamp_ns = t->ColumnInt64(6);
    topic.non_monotone_stamps = t->ColumnInt64(7);
    topic.frame_ids = SplitFrames(t->ColumnText(8));
    topic.bytes = t->ColumnInt64(9);
    log.topics.push_back(std::move(topic));
  }
  auto s = db_.Prepare("SELECT role, records, data FROM imported_streams WHERE mission_id = ?");
  if (!s.ok()) return Prefixed(path(), s.error());
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  for (;;) {
    auto row = s->Step();
    if (!row.ok()) return Prefixed(path(), row.error());
    if (!*row) break;
    const std::string role = s->ColumnText(0);
    TM_RETURN_IF_ERROR(Decode(s->ColumnBlob(2), role, s->ColumnInt64(1), what + " " + role, log));
  }
  if (!with_clouds) return log;
  auto c = db_.Prepare(
      "SELECT topic, stamp_ns, record_ns, frame_id, height, width, dropped_non_finite, points, "
      "intensity FROM imported_clouds WHERE mission_id = ? ORDER BY id");
  if (!c.ok()) return Prefixed(path(), c.error());
  TM_RETURN_IF_ERROR(c->BindInt64(1, mission_id));
  for (;;) {
    auto row = c->Step();
    if (!row.ok()) return Prefixed(path(), row.error());
    if (!*row) break;
    StampedCloud cloud;
    cloud.topic = c->ColumnText(0);
    cloud.header.stamp_ns = c->ColumnInt64(1);
    cloud.header.record_ns = c->ColumnInt64(2);
    cloud.header.frame_id = c->ColumnText(3);
    cloud.height = static_cast<uint32_t>(c->ColumnInt64(4));
    cloud.width = static_cast<uint32_t>(c->ColumnInt64(5));
    cloud.dropped_non_finite = c->ColumnInt64(6);
    const auto point_blob = c->ColumnBlob(7);
    auto points =
        PointsFromBytes(point_blob, static_cast<int64_t>(point_blob.size() / 24), what + " cloud");
    if (!points.ok()) return points.error();
    cloud.points_m = std::move(points).value();
    if (!c->ColumnIsNull(8)) {
      const auto blob = c->ColumnBlob(8);
      if (blob.size() != cloud.points_m.size() * sizeof(float)) {
        return DataLoss(what + " cloud: " + std::to_string(blob.size()) + " intensity bytes for " +
                        std::to_string(cloud.points_m.size()) + " points");
      }
      cloud.intensity.resize(cloud.points_m.size());
      if (!blob.empty()) std::memcpy(cloud.intensity.data(), blob.data(), blob.size());
    }
    log.clouds.push_back(std::move(cloud));
  }
  return log;
}

}  // namespace terramesh::db
