// The bag readers against hand-built bags with known contents (docs/io.md, "Robot logs"): a ROS 1
// bag written with rosbag's own writer API and a ROS 2 .db3 written here in SQLite + CDR (by
// eProsima Fast CDR, an independent serialiser); the real Jackal bag; the archive round trip; a
// simulated drive recorded as a bag and re-read gives the same estimate bit for bit; the
// disturbance detector on a still (BROAD) and a vibrating (Jackal) real segment.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <sqlite3.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "common/core/pose.hpp"
#include "common/estimation/imu_log.hpp"
#include "common/estimation/robot_log_streams.hpp"
#include "common/estimation/track_estimator.hpp"
#include "common/guidance/robot_sim.hpp"
#include "db/archive.hpp"
#include "ground_app/importer/bag_reader.hpp"
#include "ground_app/importer/ros2_cdr.hpp"
#include "tests/ground_app/ros1_hand_bag.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::importer {
namespace {

constexpr int64_t kT0 = 1'600'000'000'123'456'789;
constexpr int kImu = 25, kOdom = 10, kGps = 4, kMag = 5, kTwist = 6;

// The known contents, as plain values.
RobotLog Expected() {
  RobotLog log;
  for (int i = 0; i < kImu; ++i) {
    ImuMessage m;
    m.header = {kT0 + i * 10'000'000LL, 0, "imu_link"};
    m.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d(1, 2, 3).normalized()));
    for (int k = 0; k < 9; ++k) {
      m.orientation_covariance[k] = k % 4 == 0 ? 1e-4 * (k + 1) : 1e-7 * k;
      m.angular_velocity_covariance[k] = k % 4 == 0 ? 2.5e-5 : 0.0;
      m.linear_acceleration_covariance[k] = k % 4 == 0 ? 1e-3 + k : 0.0;
    }
    m.angular_velocity_radps = Eigen::Vector3d(0.1 * i, -0.2, 1.0 / (i + 1));
    m.linear_acceleration_mps2 = Eigen::Vector3d(0.01 * i, 0.3, 9.81 + 1e-3 * i);
    log.imu.push_back(m);
  }
  for (int i = 0; i < kOdom; ++i) {
    OdometryMessage m;
    // One stamp out of order (message 6 before message 5's stamp): counted, kept.
    const int64_t k = i == 6 ? 4 : i;
    m.header = {kT0 + k * 25'000'000LL + 1, 0, "odom"};
    m.child_frame_id = "base_link";
    m.position_m = Eigen::Vector3d(i, 2.0 * i, 0.0);
    m.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()));
    for (int j = 0; j < 36; ++j) {
      m.pose_covariance[j] = j % 7 == 0 ? 0.001 * (j + 1) : 0.0;
      m.twist_covariance[j] = j % 7 == 0 ? 1e6 / (j + 1) : 0.0;
    }
    m.linear_mps = Eigen::Vector3d(0.5 + 0.01 * i, 0, 0);
    m.angular_radps = Eigen::Vector3d(0, 0, -0.1 * i);
    log.wheel_odometry.push_back(m);
  }
  for (int i = 0; i < kGps; ++i) {
    NavSatFixMessage m;
    m.header = {kT0 + i * 100'000'000LL + 7, 0, "gps"};
    m.status = i == 0 ? -1 : 0;
    m.service = 1;
    m.latitude_deg = 45.5 + 1e-5 * i;
    m.longitude_deg = -73.6 - 2e-5 * i;
    m.altitude_m = 30.0 + 0.1 * i;
    for (int k = 0; k < 9; ++k) m.position_covariance[k] = k % 4 == 0 ? 4.0 : 0.0;
    m.covariance_type = 2;
    log.gps.push_back(m);
  }
  for (int i = 0; i < kMag; ++i) {
    MagneticFieldMessage m;
    m.header = {kT0 + i * 50'000'000LL + 3, 0, "imu_link"};
    m.field_t = Eigen::Vector3d(2e-5, -1e-6 * i, 4e-5);
    for (int k = 0; k < 9; ++k) m.field_covariance[k] = k % 4 == 0 ? 1e-12 : 0.0;
    log.magnetometer.push_back(m);
  }
  for (int i = 0; i < kTwist; ++i) {
    TwistMessage m;
    m.header = {kT0 + i * 40'000'000LL + 5, 0, "base_link"};
    m.linear_mps = Eigen::Vector3d(0.3, 0.0, 0.0);
    m.angular_radps = Eigen::Vector3d(0, 0, 0.05 * i);
    log.twist.push_back(m);
  }
  TransformMessage t;
  t.header = {kT0, 0, "base_link"};
  t.child_frame_id = "imu_link";
  t.translation_m = Eigen::Vector3d(0.1, 0.2, 0.3);
  t.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
  t.is_static = true;
  log.transforms.push_back(t);
  StampedCloud c;
  c.header = {kT0 + 5'000'000, 0, "lidar"};
  c.topic = "/points";
  c.height = 2;
  c.width = 3;
  for (int i = 0; i < 6; ++i) {
    if (i == 4) continue;  // written as NaN: dropped
    c.points_m.emplace_back(1.0 * i, -0.5 * i, 0.25f * static_cast<float>(i));
    c.intensity.push_back(10.0f * static_cast<float>(i));
  }
  c.dropped_non_finite = 1;
  log.clouds.push_back(c);
  return log;
}

// The cloud's payload: x, y, z float32 at 0, 4, 8, intensity float32 at 16 (a 4-byte gap).
std::vector<uint8_t> CloudBytes(const StampedCloud& c) {
  std::vector<uint8_t> data(6 * 20, 0);
  size_t kept = 0;
  for (int i = 0; i < 6; ++i) {
    float xyz[3];
    float intensity = 10.0f * static_cast<float>(i);
    if (i == 4) {
      xyz[0] = xyz[1] = xyz[2] = std::nanf("");
    } else {
      for (int k = 0; k < 3; ++k) xyz[k] = static_cast<float>(c.points_m[kept][k]);
      ++kept;
    }
    std::memcpy(&data[static_cast<size_t>(i) * 20], xyz, 12);
    std::memcpy(&data[static_cast<size_t>(i) * 20 + 16], &intensity, 4);
  }
  return data;
}

// ROS 2: CDR by Fast CDR.
using eprosima::fastcdr::Cdr;
using eprosima::fastcdr::FastBuffer;

class CdrWriter {
 public:
  CdrWriter() : cdr_(buffer_, Cdr::LITTLE_ENDIANNESS, Cdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  Cdr& cdr() { return cdr_; }
  void Header(const MessageStamp& s) {
    cdr_ << static_cast<int32_t>(s.stamp_ns / 1'000'000'000)
         << static_cast<uint32_t>(s.stamp_ns % 1'000'000'000) << s.frame_id;
  }
  void Vec(const Eigen::Vector3d& v) { cdr_ << v.x() << v.y() << v.z(); }
  void Quat(const Eigen::Quaterniond& q) { cdr_ << q.x() << q.y() << q.z() << q.w(); }
  template <size_t N>
  void Arr(const std::array<double, N>& a) {
    for (double v : a) cdr_ << v;
  }
  std::vector<uint8_t> Bytes() {
    const auto* p = reinterpret_cast<const uint8_t*>(buffer_.getBuffer());
    return std::vector<uint8_t>(p, p + cdr_.getSerializedDataLength());
  }

 private:
  FastBuffer buffer_;
  Cdr cdr_;
};

void Exec(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << err;
}

void WriteRos2(const std::filesystem::path& path, const RobotLog& e) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.string().c_str(), &db), SQLITE_OK);
  Exec(db,
       "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
       "INSERT INTO schema VALUES (3, 'humble');"
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
       "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
       "INTEGER NOT NULL, data BLOB NOT NULL);"
       "INSERT INTO topics VALUES (1, '/imu/data', 'sensor_msgs/msg/Imu', 'cdr', ''),"
       "(2, '/odom', 'nav_msgs/msg/Odometry', 'cdr', ''),"
       "(3, '/fix', 'sensor_msgs/msg/NavSatFix', 'cdr', ''),"
       "(4, '/mag', 'sensor_msgs/msg/MagneticField', 'cdr', ''),"
       "(5, '/cmd_twist', 'geometry_msgs/msg/TwistStamped', 'cdr', ''),"
       "(6, '/tf_static', 'tf2_msgs/msg/TFMessage', 'cdr', ''),"
       "(7, '/points', 'sensor_msgs/msg/PointCloud2', 'cdr', ''),"
       "(8, '/rosout', 'rcl_interfaces/msg/Log', 'cdr', '');");
  Exec(db, "BEGIN");
  sqlite3_stmt* ins = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                         -1, &ins, nullptr),
      SQLITE_OK);
  const auto put = [&](int topic, int64_t t, const std::vector<uint8_t>& bytes) {
    sqlite3_reset(ins);
    sqlite3_bind_int(ins, 1, topic);
    sqlite3_bind_int64(ins, 2, t);
    sqlite3_bind_blob(ins, 3, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(ins), SQLITE_DONE);
  };
  for (const ImuMessage& m : e.imu) {
    CdrWriter w;
    w.Header(m.header);
    w.Quat(m.orientation);
    w.Arr(m.orientation_covariance);
    w.Vec(m.angular_velocity_radps);
    w.Arr(m.angular_velocity_covariance);
    w.Vec(m.linear_acceleration_mps2);
    w.Arr(m.linear_acceleration_covariance);
    put(1, m.header.stamp_ns, w.Bytes());
  }
  int i = 0;
  for (const OdometryMessage& m : e.wheel_odometry) {
    CdrWriter w;
    w.Header(m.header);
    w.cdr() << m.child_frame_id;
    w.Vec(m.position_m);
    w.Quat(m.orientation);
    w.Arr(m.pose_covariance);
    w.Vec(m.linear_mps);
    w.Vec(m.angular_radps);
    w.Arr(m.twist_covariance);
    put(2, kT0 + (i++) * 25'000'000LL + 2, w.Bytes());
  }
  for (const NavSatFixMessage& m : e.gps) {
    CdrWriter w;
    w.Header(m.header);
    w.cdr() << static_cast<int8_t>(m.status) << static_cast<uint16_t>(m.service) << m.latitude_deg
            << m.longitude_deg << m.altitude_m;
    w.Arr(m.position_covariance);
    w.cdr() << static_cast<uint8_t>(m.covariance_type);
    put(3, m.header.stamp_ns, w.Bytes());
  }
  for (const MagneticFieldMessage& m : e.magnetometer) {
    CdrWriter w;
    w.Header(m.header);
    w.Vec(m.field_t);
    w.Arr(m.field_covariance);
    put(4, m.header.stamp_ns, w.Bytes());
  }
  for (const TwistMessage& m : e.twist) {
    CdrWriter w;
    w.Header(m.header);
    w.Vec(m.linear_mps);
    w.Vec(m.angular_radps);
    put(5, m.header.stamp_ns, w.Bytes());
  }
  {
    CdrWriter w;
    w.cdr() << static_cast<uint32_t>(1);
    w.Header(e.transforms[0].header);
    w.cdr() << e.transforms[0].child_frame_id;
    w.Vec(e.transforms[0].translation_m);
    w.Quat(e.transforms[0].rotation);
    put(6, kT0, w.Bytes());
  }
  {
    CdrWriter w;
    w.Header(e.clouds[0].header);
    w.cdr() << static_cast<uint32_t>(2) << static_cast<uint32_t>(3) << static_cast<uint32_t>(4);
    const char* names[4] = {"x", "y", "z", "intensity"};
    const uint32_t offsets[4] = {0, 4, 8, 16};
    for (int k = 0; k < 4; ++k) {
      w.cdr() << std::string(names[k]) << offsets[k] << static_cast<uint8_t>(7)
              << static_cast<uint32_t>(1);
    }
    w.cdr() << static_cast<uint8_t>(0) << static_cast<uint32_t>(20) << static_cast<uint32_t>(60);
    const std::vector<uint8_t> data = CloudBytes(e.clouds[0]);
    w.cdr() << static_cast<uint32_t>(data.size());
    for (uint8_t b : data) w.cdr() << b;
    w.cdr() << static_cast<uint8_t>(0);
    put(7, e.clouds[0].header.stamp_ns, w.Bytes());
  }
  put(8, kT0, {0, 1, 0, 0, 1, 2, 3});  // a topic nobody asked for: counted, not decoded
  sqlite3_finalize(ins);
  Exec(db, "COMMIT");
  sqlite3_close(db);
}

BagReadOptions AllTopics() {
  BagReadOptions o;
  o.topics = {{"imu", "/imu/data"},      {"wheel_odometry", "/odom"}, {"gps", "/fix"},
              {"magnetometer", "/mag"},  {"twist", "/cmd_twist"},     {"tf_static", "/tf_static"},
              {"point_cloud", "/points"}};
  return o;
}

const LogTopic* Find(const RobotLog& log, const std::string& topic) {
  for (const LogTopic& t : log.topics) {
    if (t.topic == topic) return &t;
  }
  return nullptr;
}

// Bit-for-bit equality of every decoded field (record times aside).
void ExpectContents(const RobotLog& got, const RobotLog& e) {
  ASSERT_EQ(got.imu.size(), e.imu.size());
  for (size_t i = 0; i < e.imu.size(); ++i) {
    EXPECT_EQ(got.imu[i].header.stamp_ns, e.imu[i].header.stamp_ns);
    EXPECT_EQ(got.imu[i].header.frame_id, "imu_link");
    EXPECT_EQ(got.imu[i].orientation.coeffs(), e.imu[i].orientation.coeffs());
    EXPECT_EQ(got.imu[i].orientation_covariance, e.imu[i].orientation_covariance);
    EXPECT_EQ(got.imu[i].angular_velocity_radps, e.imu[i].angular_velocity_radps);
    EXPECT_EQ(got.imu[i].angular_velocity_covariance, e.imu[i].angular_velocity_covariance);
    EXPECT_EQ(got.imu[i].linear_acceleration_mps2, e.imu[i].linear_acceleration_mps2);
    EXPECT_EQ(got.imu[i].linear_acceleration_covariance, e.imu[i].linear_acceleration_covariance);
  }
  ASSERT_EQ(got.wheel_odometry.size(), e.wheel_odometry.size());
  for (size_t i = 0; i < e.wheel_odometry.size(); ++i) {
    const OdometryMessage &a = got.wheel_odometry[i], &b = e.wheel_odometry[i];
    EXPECT_EQ(a.header.stamp_ns, b.header.stamp_ns);
    EXPECT_EQ(a.header.frame_id, "odom");
    EXPECT_EQ(a.child_frame_id, "base_link");
    EXPECT_EQ(a.position_m, b.position_m);
    EXPECT_EQ(a.orientation.coeffs(), b.orientation.coeffs());
    EXPECT_EQ(a.pose_covariance, b.pose_covariance);
    EXPECT_EQ(a.twist_covariance, b.twist_covariance);
    EXPECT_EQ(a.linear_mps, b.linear_mps);
    EXPECT_EQ(a.angular_radps, b.angular_radps);
  }
  ASSERT_EQ(got.gps.size(), e.gps.size());
  for (size_t i = 0; i < e.gps.size(); ++i) {
    EXPECT_EQ(got.gps[i].status, e.gps[i].status);
    EXPECT_EQ(got.gps[i].service, e.gps[i].service);
    EXPECT_EQ(got.gps[i].latitude_deg, e.gps[i].latitude_deg);
    EXPECT_EQ(got.gps[i].longitude_deg, e.gps[i].longitude_deg);
    EXPECT_EQ(got.gps[i].altitude_m, e.gps[i].altitude_m);
    EXPECT_EQ(got.gps[i].position_covariance, e.gps[i].position_covariance);
    EXPECT_EQ(got.gps[i].covariance_type, 2u);
  }
  ASSERT_EQ(got.magnetometer.size(), e.magnetometer.size());
  for (size_t i = 0; i < e.magnetometer.size(); ++i) {
    EXPECT_EQ(got.magnetometer[i].field_t, e.magnetometer[i].field_t);
    EXPECT_EQ(got.magnetometer[i].field_covariance, e.magnetometer[i].field_covariance);
  }
  ASSERT_EQ(got.twist.size(), e.twist.size());
  for (size_t i = 0; i < e.twist.size(); ++i) {
    EXPECT_EQ(got.twist[i].header.stamp_ns, e.twist[i].header.stamp_ns);
    EXPECT_EQ(got.twist[i].angular_radps, e.twist[i].angular_radps);
  }
  ASSERT_EQ(got.transforms.size(), 1u);
  EXPECT_TRUE(got.transforms[0].is_static);
  EXPECT_EQ(got.transforms[0].header.frame_id, "base_link");
  EXPECT_EQ(got.transforms[0].child_frame_id, "imu_link");
  EXPECT_EQ(got.transforms[0].translation_m, e.transforms[0].translation_m);
  EXPECT_EQ(got.transforms[0].rotation.coeffs(), e.transforms[0].rotation.coeffs());
  ASSERT_EQ(got.clouds.size(), 1u);
  const StampedCloud& c = got.clouds[0];
  EXPECT_EQ(c.header.frame_id, "lidar");
  EXPECT_EQ(c.header.stamp_ns, e.clouds[0].header.stamp_ns);
  EXPECT_EQ(c.topic, "/points");
  EXPECT_EQ(c.width, 3u);
  EXPECT_EQ(c.height, 2u);
  EXPECT_EQ(c.dropped_non_finite, 1);
  ASSERT_EQ(c.points_m.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(c.points_m[i][k],
                static_cast<double>(static_cast<float>(e.clouds[0].points_m[i][k])));
    }
  }
  EXPECT_EQ(c.intensity, e.clouds[0].intensity);
  // Topic bookkeeping.
  const LogTopic* odom = Find(got, "/odom");
  ASSERT_NE(odom, nullptr);
  EXPECT_EQ(odom->messages, kOdom);
  EXPECT_EQ(odom->imported, kOdom);
  EXPECT_EQ(odom->role, "wheel_odometry");
  EXPECT_EQ(odom->non_monotone_stamps, 1);  // message 6 carries message 4's stamp
  const LogTopic* imu = Find(got, "/imu/data");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->messages, kImu);
  EXPECT_EQ(imu->non_monotone_stamps, 0);
  EXPECT_EQ(imu->first_stamp_ns, kT0);
  EXPECT_EQ(imu->last_stamp_ns, kT0 + (kImu - 1) * 10'000'000LL);
  EXPECT_EQ(imu->frame_ids, std::vector<std::string>{"imu_link"});
  EXPECT_GT(imu->bytes, 0);
}

TEST(Ros1Bag, ReadsAHandBuiltBag) {
  const auto dir = test::TempDir("ros1_hand");
  const auto path = dir / "hand.bag";
  const RobotLog e = Expected();
  test::WriteRos1HandBag(path, e, CloudBytes(e.clouds[0]));
  auto got = ReadBag(path, AllTopics());
  ASSERT_TRUE(got.ok()) << got.error().ToString();
  EXPECT_EQ(got->format, "ros1");
  ExpectContents(*got, e);
  // The record time is the bag's.
  EXPECT_EQ(got->wheel_odometry[1].header.record_ns, kT0 + 25'000'000LL + 2);
}

TEST(Ros2Bag, ReadsAHandBuiltDb3) {
  const auto dir = test::TempDir("ros2_hand");
  const auto path = dir / "hand_0.db3";
  const RobotLog e = Expected();
  WriteRos2(path, e);
  auto got = ReadBag(path, AllTopics());
  ASSERT_TRUE(got.ok()) << got.error().ToString();
  EXPECT_EQ(got->format, "ros2");
  ExpectContents(*got, e);
  const LogTopic* rosout = Find(*got, "/rosout");
  ASSERT_NE(rosout, nullptr);
  EXPECT_EQ(rosout->messages, 1);
  EXPECT_EQ(rosout->imported, 0);
  EXPECT_EQ(rosout->role, "");
  // The folder form (metadata.yaml beside the .db3) reads the same.
  std::ofstream(dir / "metadata.yaml") << "rosbag2_bagfile_information: {}\n";
  auto folder = ReadBag(dir, AllTopics());
  ASSERT_TRUE(folder.ok()) << folder.error().ToString();
  EXPECT_EQ(folder->imu.size(), e.imu.size());
}

TEST(Ros2Bag, BothFormatsGiveTheSameLog) {
  const auto dir = test::TempDir("ros12_same");
  const RobotLog e = Expected();
  test::WriteRos1HandBag(dir / "a.bag", e, CloudBytes(e.clouds[0]));
  WriteRos2(dir / "b.db3", e);
  auto a = ReadBag(dir / "a.bag", AllTopics());
  auto b = ReadBag(dir / "b.db3", AllTopics());
  ASSERT_TRUE(a.ok() && b.ok());
  ExpectContents(*a, *b);
}

TEST(BagReader, RolesByTypeWhenTheRobotFileNamesNone) {
  const auto dir = test::TempDir("roles");
  test::WriteRos1HandBag(dir / "a.bag", Expected(), CloudBytes(Expected().clouds[0]));
  auto got = ReadBag(dir / "a.bag", {});
  ASSERT_TRUE(got.ok()) << got.error().ToString();
  EXPECT_EQ(got->imu.size(), static_cast<size_t>(kImu));
  EXPECT_EQ(got->wheel_odometry.size(), static_cast<size_t>(kOdom));
  EXPECT_EQ(got->transforms.size(), 1u);
  EXPECT_TRUE(got->transforms[0].is_static);
}

TEST(BagReader, BadInputGetsAClearError) {
  const auto dir = test::TempDir("bad_bags");
  test::WriteRos1HandBag(dir / "a.bag", Expected(), CloudBytes(Expected().clouds[0]));
  {
    BagReadOptions o;
    o.topics["imu"] = "/imu/raw";
    auto r = ReadBag(dir / "a.bag", o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("topic '/imu/raw' (role imu) is not in the bag"),
              std::string::npos)
        << r.error().message;
  }
  {
    BagReadOptions o;
    o.topics["imu"] = "/odom";
    auto r = ReadBag(dir / "a.bag", o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("has type nav_msgs/Odometry, which cannot play the role imu"),
              std::string::npos)
        << r.error().message;
  }
  // Truncated: the chunk data cut in half.
  {
    std::ifstream in(dir / "a.bag", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "cut.bag", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = ReadBag(dir / "cut.bag");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cut.bag"), std::string::npos) << r.error().message;
  }
  std::ofstream(dir / "text.bag") << "hello\n";
  auto text = ReadBag(dir / "text.bag");
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.error().message.find("not a ROS bag"), std::string::npos);
  auto missing = ReadBag(dir / "none.bag");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  // An SQLite file that is no rosbag2 file.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "other.db3").string().c_str(), &db), SQLITE_OK);
  Exec(db, "CREATE TABLE t(x);");
  sqlite3_close(db);
  auto other = ReadBag(dir / "other.db3");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("not a rosbag2 SQLite file"), std::string::npos)
      << other.error().message;
}

TEST(Cdr, TruncatedAndOversizedPayloadsAreRefused) {
  CdrWriter w;
  w.Header({kT0, 0, "imu"});
  const std::vector<uint8_t> full = [&] {
    w.Quat(Eigen::Quaterniond::Identity());
    return w.Bytes();
  }();
  auto r = DecodeCdrImu(full);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("orientation_covariance"), std::string::npos)
      << r.error().message;
  // A TFMessage claiming 4e9 transforms in 8 bytes.
  const std::vector<uint8_t> huge = {0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff};
  auto t = DecodeCdrTfMessage(huge);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("cannot fit"), std::string::npos);
  const std::vector<uint8_t> bad_encap = {1, 0, 0, 0};
  EXPECT_FALSE(DecodeCdrImu(bad_encap).ok());
}

TEST(BagArchive, AnImportedLogComesBackBitForBit) {
  const auto dir = test::TempDir("bag_archive");
  test::WriteRos1HandBag(dir / "a.bag", Expected(), CloudBytes(Expected().clouds[0]));
  auto log = ReadBag(dir / "a.bag", AllTopics());
  ASSERT_TRUE(log.ok());
  auto archive = db::Archive::Open((dir / "a.db").string());
  ASSERT_TRUE(archive.ok()) << archive.error().ToString();
  db::ImportedLogInfo info;
  info.name = "hand";
  info.robot_name = "test";
  info.robot_file = "name: test\n";
  info.imported_at = FromUnixNanos(kT0);
  auto id = archive->AddImportedLog(info, *log);
  ASSERT_TRUE(id.ok()) << id.error().ToString();
  auto mission = archive->GetMission(*id);
  ASSERT_TRUE(mission.ok());
  EXPECT_EQ(mission->kind, db::MissionKind::kImported);
  auto back = archive->LoadImportedLog(*id);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ExpectContents(*back, *log);
  EXPECT_EQ(back->topics.size(), log->topics.size());
  for (size_t i = 0; i < log->imu.size(); ++i) {
    EXPECT_EQ(back->imu[i].header.record_ns, log->imu[i].header.record_ns);
  }
  auto got_info = archive->GetImportedLogInfo(*id);
  ASSERT_TRUE(got_info.ok());
  EXPECT_EQ(got_info->robot_file, "name: test\n");
  EXPECT_EQ(got_info->format, "ros1");
  EXPECT_TRUE(archive->IntegrityCheck().ok());
  EXPECT_FALSE(archive->LoadImportedLog(*id + 1).ok());
}

TEST(BagArchive, OutOfOrderStampsAreDroppedAndCounted) {
  // Message 6 of /odom carries message 4's stamp: the estimator's stream drops it, says so.
  estimation::RobotConfig robot;
  auto ls = estimation::StreamsFromLog(Expected(), robot);
  ASSERT_TRUE(ls.ok()) << ls.error().ToString();
  EXPECT_EQ(ls->dropped_wheels, 1);
  EXPECT_EQ(ls->dropped_imu, 0);
  EXPECT_EQ(ls->streams.wheels.size(), static_cast<size_t>(kOdom - 1));
  EXPECT_EQ(ls->streams.imu.size(), static_cast<size_t>(kImu));
  EXPECT_EQ(ls->t0_ns, kT0);
  // Only fixes with status >= 0 (the first has none): 3, in ENU about the first good one.
  EXPECT_EQ(ls->gps_track.size(), 3u);
  EXPECT_EQ(ls->gps_track.front().p_m, Eigen::Vector3d::Zero());
  EXPECT_TRUE(ls->streams.gps.front().covariance.isApprox(4.0 * Eigen::Matrix3d::Identity()));
}

TEST(BagArchive, StaticTfGivesTheMounting) {
  const auto dir = test::TempDir("bag_tf");
  test::WriteRos1HandBag(dir / "a.bag", Expected(), CloudBytes(Expected().clouds[0]));
  auto log = ReadBag(dir / "a.bag", AllTopics());
  ASSERT_TRUE(log.ok());
  estimation::RobotConfig robot;
  robot.imu.mounting.from_tf = true;
  ASSERT_TRUE(estimation::ResolveMountings(*log, robot).ok());
  EXPECT_FALSE(robot.imu.mounting.from_tf);
  EXPECT_TRUE(robot.imu.mounting.t_base_sensor_m.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(robot.imu.mounting.q_base_sensor.isApprox(
      Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()))));
  robot.base_frame = "chassis";
  robot.imu.mounting.from_tf = true;
  const Status s = estimation::ResolveMountings(*log, robot);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("no static transform from 'chassis' to 'imu_link'"),
            std::string::npos);
}

// A simulated drive recorded as a bag and re-read: the same estimate, bit for bit.
TEST(SimulatedBag, ReReadGivesTheSameEstimateBitForBit) {
  sim::AnalyticGroundConfig gc;
  gc.grade_x = 0.03;
  const sim::AnalyticGround ground(gc);
  estimation::RobotConfig robot;
  robot.heading.source = estimation::HeadingSource::kNone;
  robot.imu.mounting.q_base_sensor =
      Eigen::Quaterniond(RotationFromRollPitchYaw(kPi / 2, 0, kPi / 2));
  robot.imu.mounting.t_base_sensor_m = Eigen::Vector3d(0.3, 0.4, 0);
  guidance::SimDriveConfig d;
  d.commands = {{3, 0, 0}, {20, 0.4, 0.0}, {8, 0.3, 0.4}, {20, 0.4, -0.1}, {4, 0, 0}};
  auto sim_log = guidance::SimulateDriveLog(ground, robot, d, 7);
  ASSERT_TRUE(sim_log.ok()) << sim_log.error().ToString();
  const auto dir = test::TempDir("sim_bag");
  const std::map<std::string, std::string> topics = {{"imu", "/imu/data"},
                                                     {"wheel_odometry", "/wheel_odom"}};
  ASSERT_TRUE(WriteRos1Bag(dir / "sim.bag", sim_log->log, topics).ok());
  BagReadOptions o;
  o.topics = topics;
  auto back = ReadBag(dir / "sim.bag", o);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->imu.size(), sim_log->log.imu.size());
  const auto estimate = [&](const RobotLog& log) {
    auto s = estimation::StreamsFromLog(log, robot);
    TM_CHECK(s.ok()) << s.error().ToString();
    auto e = estimation::EstimateTrack(s->streams, robot);
    TM_CHECK(e.ok()) << e.error().ToString();
    return std::move(e).value();
  };
  const estimation::TrackEstimate a = estimate(sim_log->log);
  const estimation::TrackEstimate b = estimate(*back);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    ASSERT_EQ(a.rows[i].t_s, b.rows[i].t_s) << i;
    ASSERT_EQ(a.rows[i].p_map, b.rows[i].p_map) << i;
    ASSERT_EQ(a.rows[i].q_map_base.coeffs(), b.rows[i].q_map_base.coeffs()) << i;
  }
  EXPECT_EQ(a.initial_attitude_source, "still period");
  EXPECT_GT(a.stats.distance_m, 10.0);
  // And through the CSVs `archive export log` writes (17 digits): the same again.
  auto s = estimation::StreamsFromLog(*back, robot);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(estimation::WriteImuInputsCsv(dir / "IMU.csv", s->streams.imu).ok());
  ASSERT_TRUE(estimation::WriteWheelCsv(dir / "WHEELS.csv", s->streams.wheels).ok());
  auto imu = estimation::ReadImuCsv(dir / "IMU.csv");
  auto wheels = estimation::ReadWheelCsv(dir / "WHEELS.csv");
  ASSERT_TRUE(imu.ok() && wheels.ok());
  auto c = estimation::EstimateTrack(estimation::StreamsFromImuLog(*imu, *wheels), robot);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->rows.size(), a.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    ASSERT_EQ(a.rows[i].p_map, c->rows[i].p_map) << i;
  }
}

// The Jackal bag (robot_localization's test bag 2): every message counted, stamps monotone,
// frames and covariances as recorded.
TEST(JackalBag, EveryMessageCountedFramesAndCovariancesKept) {
  TM_REQUIRE_DATA("odometry/jackal_rl_test2/test2.bag");
  auto log = ReadBag(test::DataDir() / "odometry/jackal_rl_test2/test2.bag");
  ASSERT_TRUE(log.ok()) << log.error().ToString();
  ASSERT_EQ(log->imu.size(), 3061u);
  ASSERT_EQ(log->wheel_odometry.size(), 3060u);
  const LogTopic* imu = Find(*log, "/imu/data");
  const LogTopic* odom = Find(*log, "/jackal_velocity_controller/odom");
  ASSERT_NE(imu, nullptr);
  ASSERT_NE(odom, nullptr);
  EXPECT_EQ(imu->messages, 3061);
  EXPECT_EQ(odom->messages, 3060);
  EXPECT_EQ(imu->non_monotone_stamps, 0);
  EXPECT_EQ(odom->non_monotone_stamps, 0);
  EXPECT_EQ(imu->frame_ids, std::vector<std::string>{"base_link"});
  EXPECT_EQ(odom->frame_ids, std::vector<std::string>{"odom"});
  EXPECT_EQ(log->wheel_odometry.front().child_frame_id, "base_link");
  EXPECT_EQ(log->imu.front().angular_velocity_covariance[0], 2.5e-5);
  EXPECT_EQ(log->imu.front().orientation_covariance[8], 2.5e-5);
  EXPECT_EQ(log->wheel_odometry.front().pose_covariance[14], 1e6);
  EXPECT_EQ(log->wheel_odometry.front().twist_covariance[35], 0.03);
  EXPECT_NEAR(static_cast<double>(imu->last_stamp_ns - imu->first_stamp_ns) * 1e-9, 61.2, 0.05);
  // The last odometry pose as SOURCE.md says: (-9.13, 21.71).
  EXPECT_NEAR(log->wheel_odometry.back().position_m.x(), -9.13, 0.01);
  EXPECT_NEAR(log->wheel_odometry.back().position_m.y(), 21.71, 0.01);
}

// The detector on real data: no window on a still IMU (BROAD, its still start, as a rover standing
// on its wheels), few on the vibrating Jackal drive with its robot file, and a shove added to that
// drive is caught.
TEST(RealData, TheDetectorOnAStillAndAVibratingSegment) {
  TM_REQUIRE_DATA("imu/broad/02_undisturbed_slow_rotation_B.csv");
  TM_REQUIRE_DATA("odometry/jackal_rl_test2/test2.bag");
  {
    auto broad =
        estimation::ReadImuCsv(test::DataDir() / "imu/broad/02_undisturbed_slow_rotation_B.csv");
    ASSERT_TRUE(broad.ok());
    estimation::ImuLog still = *broad;
    size_t n = 0;
    while (n < still.imu.size() && !still.movement[n]) ++n;
    ASSERT_GT(n, 500u) << "BROAD trial 02 starts with a still period";
    still.imu.resize(n);
    still.has_heading = still.has_reference = still.has_movement = false;
    std::vector<estimation::WheelReading> standing;
    for (double t = 0.0; t <= still.imu.back().t_s; t += 0.05) standing.push_back({t, 0.0, 0.0});
    estimation::RobotConfig r = estimation::SimulatedRoverConfig();  // no tuning to BROAD
    r.heading.source = estimation::HeadingSource::kNone;
    r.estimator.disturbance = estimation::DisturbanceMode::kDetect;
    auto est = estimation::EstimateTrack(estimation::StreamsFromImuLog(still, standing), r);
    ASSERT_TRUE(est.ok()) << est.error().ToString();
    std::printf("BROAD still: %zu samples, %.1f s, %lld windows\n", n, est->duration_s,
                static_cast<long long>(est->stats.disturbances_detected_only));
    EXPECT_EQ(est->stats.disturbances_detected_only, 0);
    EXPECT_EQ(est->initial_attitude_source, "still period");
  }
  auto robot = estimation::LoadRobotFile(std::filesystem::path(TERRAMESH_SOURCE_DIR) /
                                         "docs/robots/jackal.yaml");
  ASSERT_TRUE(robot.ok()) << robot.error().ToString();
  BagReadOptions o;
  o.topics = robot->topics;
  auto log = ReadBag(test::DataDir() / "odometry/jackal_rl_test2/test2.bag", o);
  ASSERT_TRUE(log.ok());
  auto streams = estimation::StreamsFromLog(*log, *robot);
  ASSERT_TRUE(streams.ok());
  auto drive = estimation::EstimateTrack(streams->streams, *robot);
  ASSERT_TRUE(drive.ok()) << drive.error().ToString();
  const double held = drive->stats.disturbance_s / drive->duration_s;
  std::printf("Jackal drive: %lld windows, %.1f s of %.1f s held (%.1f %%), saturated %d\n",
              static_cast<long long>(drive->stats.disturbances_detected_only),
              drive->stats.disturbance_s, drive->duration_s, 100 * held,
              drive->stats.disturbance_saturated ? 1 : 0);
  // Detect mode: the windows (hard turns of a skid-steer robot) are reported, gravity is never
  // suspended, nothing is integrated.
  EXPECT_GT(drive->stats.disturbances_detected_only, 0);
  EXPECT_EQ(drive->stats.disturbances, 0);
  EXPECT_EQ(drive->stats.gravity_suspended, 0);
  EXPECT_EQ(drive->stats.disturbance_displacement_m, 0.0);
  EXPECT_LT(held, 0.5);
  for (const auto& w : drive->disturbance_windows) EXPECT_GT(w.threshold_mps2, 0.5);
  // Integrate mode on the same drive: the time it may hold is bounded by the budget, and said.
  estimation::RobotConfig integrate = *robot;
  integrate.estimator.disturbance = estimation::DisturbanceMode::kIntegrate;
  integrate.estimator.disturbance_max_fraction = 0.2;
  auto bounded = estimation::EstimateTrack(streams->streams, integrate);
  ASSERT_TRUE(bounded.ok());
  std::printf(
      "Jackal, integrate, 20 %% budget: %lld integrated, %lld detected only, saturated "
      "%d at %.1f s\n",
      static_cast<long long>(bounded->stats.disturbances),
      static_cast<long long>(bounded->stats.disturbances_detected_only),
      bounded->stats.disturbance_saturated ? 1 : 0, bounded->stats.disturbance_saturated_at_s);
  EXPECT_TRUE(bounded->stats.disturbance_saturated);
  EXPECT_GT(bounded->stats.disturbances_detected_only, 0);
  // A shove of 0.3 m to the left over 1 s at t = 50 s (raised-cosine velocity): each IMU sample
  // reads its exact mean acceleration along the body y axis on top of the real data.
  estimation::SensorStreams pushed = streams->streams;
  const double t0 = 50.0, T = 1.0, d = 0.3;
  const auto vel = [&](double t) {
    if (t <= t0) return 0.0;
    if (t >= t0 + T) return 0.0;
    return d / T * (1.0 - std::cos(2 * kPi * (t - t0) / T));
  };
  for (size_t i = 1; i < pushed.imu.size(); ++i) {
    const double ta = pushed.imu[i - 1].t_s, tb = pushed.imu[i].t_s;
    pushed.imu[i].accel_mps2.y() += (vel(tb) - vel(ta)) / (tb - ta);
  }
  auto shoved = estimation::EstimateTrack(pushed, *robot);
  ASSERT_TRUE(shoved.ok());
  bool caught = false;
  for (const auto& w : shoved->disturbance_windows) {
    caught = caught || (w.detected_s >= t0 && w.detected_s <= t0 + T);
  }
  EXPECT_TRUE(caught) << "the shove at t = 50 s was not detected";
}

// The fuzzers' seed corpora load, and the inputs they once failed on give a named error (or,
// for the zero-width cloud, no points) in the ordinary build.
TEST(FuzzCorpus, SeedsLoadAndRegressionsAreRefused) {
  const std::filesystem::path root =
      std::filesystem::path(TERRAMESH_SOURCE_DIR) / "tests/fuzz/corpus";
  auto seed = ReadRos1Bag(root / "ros1_bag/hand_built.bag");
  ASSERT_TRUE(seed.ok()) << seed.error().ToString();
  EXPECT_EQ(seed->imu.size(), static_cast<size_t>(kImu));
  auto bad = ReadRos1Bag(root / "ros1_bag/regression_index_offset");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("a damaged bag"), std::string::npos) << bad.error().message;
  int decoded = 0;
  for (const auto& e : std::filesystem::directory_iterator(root / "ros2_cdr")) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
    ASSERT_FALSE(b.empty());
    const std::span<const uint8_t> payload(b.data() + 1, b.size() - 1);
    const std::string name = e.path().filename().string();
    if (name == "regression_zero_width_cloud") {
      auto c = DecodeCdrPointCloud2(payload);
      if (c.ok()) {
        EXPECT_TRUE(c->points_m.empty());
      }
      continue;
    }
    bool ok = false;
    switch (b[0] % 7) {
      case 0:
        ok = DecodeCdrImu(payload).ok();
        break;
      case 1:
        ok = DecodeCdrMagneticField(payload).ok();
        break;
      case 2:
        ok = DecodeCdrNavSatFix(payload).ok();
        break;
      case 3:
        ok = DecodeCdrOdometry(payload).ok();
        break;
      case 4:
        ok = DecodeCdrTwistStamped(payload).ok();
        break;
      case 5:
        ok = DecodeCdrTfMessage(payload).ok();
        break;
      default:
        ok = DecodeCdrPointCloud2(payload).ok();
        break;
    }
    EXPECT_TRUE(ok) << name;
    ++decoded;
  }
  EXPECT_EQ(decoded, 7);
}

}  // namespace
}  // namespace terramesh::importer
