// The drivers: NMEA-0183 heading sentences and the IMU's binary packet as byte streams (good
// frames, corrupt checksums, split and merged reads, noise), then both over a real pseudo-terminal
// (openpty) that the test drives as the device, including a device that goes silent (a TIMEOUT
// status, never a hang) and one that is unplugged (CLOSED); the simulated body and its drivers;
// the replay LIDAR over a folder and over an archived mission.
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "common/core/spherical.hpp"
#include "common/io/scan_io.hpp"
#include "db/archive.hpp"
#include "rover_server/drivers/archive_scans.hpp"
#include "rover_server/drivers/imu_packet.hpp"
#include "rover_server/drivers/lidar_driver.hpp"
#include "rover_server/drivers/nmea.hpp"
#include "rover_server/drivers/serial_sensors.hpp"
#include "rover_server/drivers/sim_body.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::rover {
namespace {

using namespace std::chrono_literals;

TEST(NmeaTest, ChecksumsOfPublishedSentences) {
  // Example sentences with their published checksums (gpsd's NMEA reference; the XOR of the body).
  EXPECT_EQ(MakeNmeaSentence("GPHDT,274.07,T"), "$GPHDT,274.07,T*03\r\n");
  EXPECT_EQ(MakeNmeaSentence("HCHDG,101.1,,,7.1,W"), "$HCHDG,101.1,,,7.1,W*3C\r\n");
  NmeaParser p;
  auto h = p.Feed("$HCHDG,101.1,,,7.1,W*3C\r\n$GPHDT,274.07,T*03\r\n");
  ASSERT_EQ(h.size(), 2u);
  EXPECT_NEAR(h[0].true_heading_deg, 94.0, 1e-9);  // magnetic 101.1, variation 7.1 W
  EXPECT_NEAR(h[1].true_heading_deg, 274.07, 1e-9);
  EXPECT_EQ(MakeNmeaSentence("GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"),
            "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76\r\n");
}

TEST(NmeaTest, HdtAndHdgGoodSplitMergedAndCorrupt) {
  NmeaParser p;
  // HDG: magnetic 100.0, deviation 2.5 W, variation 10.0 E -> true 107.5.
  const std::string hdg = MakeNmeaSentence("HCHDG,100.0,2.5,W,10.0,E");
  const std::string hdt = MakeNmeaSentence("HEHDT,45.5,T");
  const std::string stream = "garbage" + hdt + hdg + MakeNmeaSentence("GPGLL,1,N,2,E") + hdt;
  // One byte at a time: sentences split across every possible read boundary.
  std::vector<NmeaHeading> got;
  for (char c : stream) {
    auto h = p.Feed(std::string_view(&c, 1));
    got.insert(got.end(), h.begin(), h.end());
  }
  ASSERT_EQ(got.size(), 3u);
  EXPECT_DOUBLE_EQ(got[0].true_heading_deg, 45.5);
  EXPECT_EQ(got[0].type, "HDT");
  EXPECT_EQ(got[0].talker, "HE");
  EXPECT_DOUBLE_EQ(got[1].true_heading_deg, 107.5);
  EXPECT_EQ(got[1].type, "HDG");
  EXPECT_EQ(p.stats().unsupported, 1);
  EXPECT_EQ(p.stats().bad(), 0);
  // Merged in one read, with one corrupt byte in the middle sentence.
  std::string corrupt = hdt;
  corrupt[8] = '6';  // 45.5 -> 46.5 without fixing the checksum
  auto merged = p.Feed(hdt + corrupt + hdg);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(p.stats().bad_checksum, 1);
  EXPECT_NE(p.last_error().find("checksum"), std::string::npos) << p.last_error();
  // Missing checksum, malformed heading, out of range, overlong.
  p.Feed("$HEHDT,45.5,T\r\n");
  EXPECT_EQ(p.stats().missing_checksum, 1);
  p.Feed(MakeNmeaSentence("HEHDT,4x.5,T"));
  p.Feed(MakeNmeaSentence("HEHDT,361.0,T"));
  EXPECT_EQ(p.stats().malformed, 2);
  p.Feed("$HEHDT," + std::string(100, '1') + ",T*00\r\n");
  EXPECT_EQ(p.stats().overlong, 1);
  EXPECT_EQ(p.Feed(hdt).size(), 1u);  // recovers
}

TEST(NmeaTest, HeadingToMapYaw) {
  EXPECT_NEAR(MapYawFromHeadingDeg(0.0), kPi / 2, 1e-12);  // north
  EXPECT_NEAR(MapYawFromHeadingDeg(90.0), 0.0, 1e-12);     // east = map x
  EXPECT_NEAR(MapYawFromHeadingDeg(180.0), -kPi / 2, 1e-12);
  EXPECT_NEAR(std::abs(MapYawFromHeadingDeg(270.0)), kPi, 1e-12);
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.0, 3.1}) {
    EXPECT_NEAR(MapYawFromHeadingDeg(HeadingDegFromMapYaw(yaw)), yaw, 1e-12);
  }
}

ImuPacket MakePacket(uint32_t t_us, float g) {
  ImuPacket p;
  p.t_us = t_us;
  p.gyro_radps = {g, -g, 0.5f * g};
  p.accel_mps2 = {0.1f, -0.2f, 9.81f};
  p.temp_c = 21.5f;
  return p;
}

TEST(ImuPacketTest, CrcKnownAnswerRoundTripSplitMergedCorruptAndResync) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Crc16CcittFalse(check, 9), 0x29B1);  // the catalogued check value of CRC-16/CCITT-FALSE
  std::vector<uint8_t> stream;
  for (uint32_t i = 0; i < 5; ++i) {
    auto b = EncodeImuPacket(MakePacket(1000 * i, 0.01f * static_cast<float>(i)));
    ASSERT_EQ(b.size(), kImuSamplePacket);
    if (i == 2) b[10] ^= 0x40;  // corrupt packet 2's payload
    if (i == 3) stream.insert(stream.end(), {0xAA, 0x00, 0x13, 0xAA});  // noise with a false sync
    stream.insert(stream.end(), b.begin(), b.end());
  }
  // Uneven reads: 1, 2, 3, ... bytes.
  ImuPacketParser p;
  std::vector<ImuPacket> got;
  size_t pos = 0, step = 1;
  while (pos < stream.size()) {
    const size_t n = std::min(step++, stream.size() - pos);
    auto packets = p.Feed(stream.data() + pos, n);
    got.insert(got.end(), packets.begin(), packets.end());
    pos += n;
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(p.stats().bad_crc, 1);
  EXPECT_EQ(got[2].t_us, 3000u);
  EXPECT_EQ(got[3].t_us, 4000u);
  EXPECT_EQ(got[1].gyro_radps, MakePacket(1000, 0.01f).gyro_radps);
  EXPECT_EQ(got[1].accel_mps2.z(), 9.81f);
  EXPECT_EQ(got[1].temp_c, 21.5f);
  // A wrong length field is a framing error, not a crash; the next packet is found.
  auto bad = EncodeImuPacket(MakePacket(7, 0));
  bad[2] = 200;
  auto good = EncodeImuPacket(MakePacket(8, 0));
  bad.insert(bad.end(), good.begin(), good.end());
  auto after = p.Feed(bad.data(), bad.size());
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].t_us, 8u);
  EXPECT_EQ(p.stats().bad_length, 1);
}

// A pseudo-terminal: the test writes the device's bytes on the master, the driver opens the slave.
struct Pty {
  Pty() {
    char name[256];
    termios raw{};
    cfmakeraw(&raw);
    EXPECT_EQ(openpty(&master, &slave, name, &raw, nullptr), 0);
    path = name;
  }
  ~Pty() {
    if (master >= 0) close(master);
    if (slave >= 0) close(slave);
  }
  void Write(const std::string& s) const { Write(s.data(), s.size()); }
  void Write(const void* p, size_t n) const {
    ASSERT_EQ(write(master, p, n), static_cast<ssize_t>(n));
  }
  int master = -1, slave = -1;
  std::string path;
};

template <class Pred>
bool WaitFor(Pred pred, std::chrono::milliseconds timeout = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

TEST(SerialCompassTest, OverAPtyGoodCorruptSilentAndClosed) {
  Pty pty;
  auto driver = SerialCompassDriver::Open({pty.path, 9600, 0.3});
  ASSERT_TRUE(driver.ok()) << driver.error().ToString();
  SerialCompassDriver& d = **driver;
  EXPECT_EQ(d.Health(0).status, DriverStatus::kStarting);
  std::string bad = MakeNmeaSentence("HEHDT,90.0,T");
  bad[bad.size() - 3] = bad[bad.size() - 3] == '0' ? '1' : '0';
  // A sentence split over two writes, then a corrupt one and a good one merged in one write.
  const std::string first = MakeNmeaSentence("HEHDT,90.0,T");
  pty.Write(first.substr(0, 5));
  std::this_thread::sleep_for(20ms);
  pty.Write(first.substr(5) + bad + MakeNmeaSentence("HCHDG,0.0,,,,"));
  ASSERT_TRUE(WaitFor([&] { return d.stats().good == 2; }));
  EXPECT_EQ(d.stats().bad_checksum, 1);
  auto readings = d.Poll(5.0);
  ASSERT_EQ(readings.size(), 2u);
  EXPECT_NEAR(readings[0].heading_rad, 0.0, 1e-12);      // 90 deg true = east = map x
  EXPECT_NEAR(readings[1].heading_rad, kPi / 2, 1e-12);  // north
  EXPECT_LT(readings[0].t_s, readings[1].t_s);
  DriverHealth h = d.Health(5.0);
  EXPECT_EQ(h.status, DriverStatus::kOk);
  EXPECT_EQ(h.bad_frames, 1);
  EXPECT_NE(h.message.find("checksum"), std::string::npos);
  // The device goes silent: TIMEOUT after 0.3 s, reported at once (Poll never blocks).
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(WaitFor([&] { return d.Health(0).status == DriverStatus::kTimeout; }));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 250ms);
  EXPECT_TRUE(d.Poll(6.0).empty());
  EXPECT_NE(d.Health(0).Describe().find("TIMEOUT"), std::string::npos);
  // It comes back.
  pty.Write(MakeNmeaSentence("HEHDT,180.0,T"));
  ASSERT_TRUE(WaitFor([&] { return d.Health(0).status == DriverStatus::kOk; }));
  // Unplugged: the master closes, the slave read fails.
  close(pty.master);
  pty.master = -1;
  close(pty.slave);
  pty.slave = -1;
  ASSERT_TRUE(WaitFor([&] { return d.Health(0).status == DriverStatus::kClosed; }));
}

TEST(SerialImuTest, OverAPtyTimesFromTheDeviceClockAndTimeout) {
  Pty pty;
  auto driver = SerialImuDriver::Open({pty.path, 115200, 0.2});
  ASSERT_TRUE(driver.ok()) << driver.error().ToString();
  SerialImuDriver& d = **driver;
  std::vector<uint8_t> bytes;
  // t_us wraps around 2^32 between the second and third sample.
  const uint32_t t[] = {4294960000u, 4294965000u, 2704u, 7704u};
  for (int i = 0; i < 4; ++i) {
    auto b = EncodeImuPacket(MakePacket(t[i], 0.02f));
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
  auto corrupt = EncodeImuPacket(MakePacket(1, 0));
  corrupt[kImuSamplePacket - 1] ^= 1;
  bytes.insert(bytes.begin() + 60, corrupt.begin(), corrupt.end());  // inside packet 2: resync
  pty.Write(bytes.data(), 37);
  std::this_thread::sleep_for(20ms);
  pty.Write(bytes.data() + 37, bytes.size() - 37);
  ASSERT_TRUE(WaitFor([&] { return d.stats().good >= 3; }));
  std::this_thread::sleep_for(50ms);
  auto readings = d.Poll(100.0);
  // Packet 2 is cut by the corrupt packet inserted into it, so its CRC fails too.
  ASSERT_GE(readings.size(), 3u);
  EXPECT_DOUBLE_EQ(readings[0].t_s, 100.0);
  EXPECT_NEAR(readings.back().t_s - readings[0].t_s, (7704.0 + 4294967296.0 - 4294960000.0) * 1e-6,
              1e-9);
  EXPECT_NEAR(readings[0].gyro_radps.x(), 0.02, 1e-7);
  EXPECT_GE(d.stats().bad(), 1);
  EXPECT_EQ(d.Health(100).status, DriverStatus::kOk);
  ASSERT_TRUE(WaitFor([&] { return d.Health(0).status == DriverStatus::kTimeout; }));
}

TEST(SerialPortTest, AMissingDeviceIsUnavailableNamingIt) {
  auto d = SerialImuDriver::Open({"/dev/does-not-exist-tm", 115200, 0.2});
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, ErrorCode::kUnavailable);
  EXPECT_NE(d.error().message.find("/dev/does-not-exist-tm"), std::string::npos);
  EXPECT_EQ(SerialImuDriver::Open({"", 115200, 0.2}).error().code, ErrorCode::kInvalidArgument);
}

TEST(SimBodyTest, SensorsAtTheirRatesAndASilentSensorTimesOut) {
  sim::AnalyticGround ground(sim::AnalyticGroundConfig{});
  SimBodyConfig config;
  config.faults.imu_silent_after_m = 0.5;
  auto body = SimBody::Create(ground, config, 0, 0, 0, 7);
  ASSERT_TRUE(body.ok());
  SimImuDriver imu(**body, 0.1);
  SimWheelDriver wheels(**body, 0.2);
  SimCompassDriver compass(**body, 0.5);
  SimDrive drive(**body);
  const double dt = 0.01;
  for (int k = 1; k <= 100; ++k) ASSERT_TRUE((*body)->Step(dt).ok());
  EXPECT_EQ(imu.Poll(1.0).size(), 100u);     // every step
  EXPECT_EQ(wheels.Poll(1.0).size(), 50u);   // 50 Hz
  EXPECT_EQ(compass.Poll(1.0).size(), 10u);  // 10 Hz
  EXPECT_TRUE(imu.Health(1.0).ok());
  ASSERT_TRUE(drive.Command({0.25, 0.0}, 1.0).ok());
  double t = 1.0;
  while ((*body)->odometer_m() < 1.0) {
    ASSERT_TRUE((*body)->Step(dt).ok());
    t += dt;
    imu.Poll(t);
    wheels.Poll(t);
  }
  EXPECT_EQ(imu.Health(t).status, DriverStatus::kTimeout);  // silent since 0.5 m
  EXPECT_TRUE(wheels.Health(t).ok());
  EXPECT_GT((*body)->T_map_base().translation().x(), 0.9);
}

TEST(ReplayLidarTest, ScansInNameOrderWithPosesAndAClearEnd) {
  const auto dir = test::TempDir("replay_lidar");
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 2; ++i) {
    Scan s;
    s.grid = {2, 2, 0.0, 0.0, 0.01, 0.01};
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) {
        s.points_scanner.push_back(DirectionFromAngles(c * 0.01, r * 0.01) * (10.0 + i));
        s.row.push_back(r);
        s.col.push_back(c);
      }
    }
    s.T_map_scanner_estimated = MakePose(i, 0, 1.5, 0, 0, 0);
    ASSERT_TRUE(io::WriteScan(dir / ("scan_" + std::to_string(i) + ".ply"), s).ok());
  }
  std::ofstream(dir / "poses.txt") << "scan_1.ply 1 0 0 5  0 1 0 6  0 0 1 7  0 0 0 1\n";
  auto lidar = ReplayLidarDriver::Open(dir, Pose3::Identity());
  ASSERT_TRUE(lidar.ok()) << lidar.error().ToString();
  auto a = (*lidar)->Acquire(Pose3::Identity(), 0, {});
  auto b = (*lidar)->Acquire(Pose3::Identity(), 0, {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(a->points_scanner[0].norm(), 10.0, 1e-12);
  EXPECT_EQ(a->T_map_scanner_estimated.translation(), Eigen::Vector3d(0, 0, 1.5));
  EXPECT_EQ(b->T_map_scanner_estimated.translation(), Eigen::Vector3d(5, 6, 7));  // poses.txt
  auto c = (*lidar)->Acquire(Pose3::Identity(), 0, {});
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, ErrorCode::kOutOfRange);
  EXPECT_NE(c.error().message.find("all 2 scans replayed"), std::string::npos);
  EXPECT_EQ(ReplayLidarDriver::Open(dir / "nope", Pose3::Identity()).error().code,
            ErrorCode::kNotFound);
  std::ofstream(dir / "poses.txt") << "scan_1.ply 1 2 3\n";
  auto bad = ReplayLidarDriver::Open(dir, Pose3::Identity());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("line 1"), std::string::npos);
}

TEST(ReplayLidarTest, AnArchivedMissionsScansInOrderBitForBit) {
  const auto dir = test::TempDir("replay_archive");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.db").string();
  std::vector<Scan> stored;
  std::vector<int64_t> ids;
  {
    auto archive = db::Archive::Open(path);
    ASSERT_TRUE(archive.ok());
    db::MissionRecord m;
    m.name = "two-stops";
    m.uid = "u";
    auto mission = archive->AddMission(m);
    ASSERT_TRUE(mission.ok());
    m.name = "other";
    m.uid = "v";
    ASSERT_TRUE(archive->AddMission(m).ok());
    for (int i = 0; i < 3; ++i) {
      Scan s;
      s.grid = {2, 3, 0.0, 0.0, 0.01, 0.01};
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 3; ++c) {
          s.points_scanner.push_back(DirectionFromAngles(c * 0.01, r * 0.01) *
                                     (10.0 + i + 0.1 * c + 1.0 / 3.0));
          s.row.push_back(r);
          s.col.push_back(c);
        }
      }
      s.T_map_scanner_estimated = MakePose(3.0 * i + 0.1, 2.0, 1.5, 0.01, 0.02, 0.3 + i);
      s.T_map_scanner_true = MakePose(3.0 * i, 2.0, 1.5, 0.0, 0.0, 0.3 + i);
      s.source = "sim";
      // The scan of mission 2 is stored between the two of mission 1: it is not replayed.
      db::ScanOrigin origin;
      origin.mission_id = i == 1 ? 2 : *mission;
      auto id = archive->AddScan(s, origin);
      ASSERT_TRUE(id.ok()) << id.error().ToString();
      if (i != 1) {
        stored.push_back(s);
        ids.push_back(*id);
      }
    }
  }
  auto source = ArchiveScans::Open(path, 1);
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  EXPECT_EQ((*source)->size(), 2u);
  EXPECT_TRUE((*source)->first_pose_is_truth());  // the truth, where the points were taken
  EXPECT_TRUE((*source)->T_map_scanner_first().isApprox(*stored[0].T_map_scanner_true, 0.0));
  ReplayLidarDriver lidar(std::move(source).value(), MakePose(0, 0, 1.2, 0, 0, 0));
  EXPECT_EQ(lidar.Describe(), "replay archive " + path + " mission 1 (2 scans)");
  for (size_t k = 0; k < stored.size(); ++k) {
    auto scan = lidar.Acquire(MakePose(50, 50, 0, 0, 0, 0), 0, {});
    ASSERT_TRUE(scan.ok()) << scan.error().ToString();
    EXPECT_EQ(scan->points_scanner, stored[k].points_scanner);  // bit for bit
    EXPECT_EQ(scan->row, stored[k].row);
    EXPECT_TRUE(scan->T_map_scanner_estimated.isApprox(stored[k].T_map_scanner_estimated, 0.0));
    ASSERT_TRUE(scan->T_map_scanner_true.has_value());
    EXPECT_TRUE(scan->T_map_scanner_true->isApprox(*stored[k].T_map_scanner_true, 0.0));
    EXPECT_EQ(scan->source, "archive " + path + " scan " + std::to_string(ids[k]));
  }
  auto end = lidar.Acquire(Pose3::Identity(), 0, {});
  ASSERT_FALSE(end.ok());
  EXPECT_EQ(end.error().code, ErrorCode::kOutOfRange);
  EXPECT_NE(end.error().message.find("all 2 scans replayed"), std::string::npos);
  EXPECT_EQ(lidar.Health().good_frames, 2);

  // The archive's only mission is 0's default; with two it must be named.
  auto unnamed = ArchiveScans::Open(path, 0);
  ASSERT_FALSE(unnamed.ok());
  EXPECT_NE(unnamed.error().message.find("holds 2 missions (1 'two-stops', 2 'other')"),
            std::string::npos)
      << unnamed.error().message;
  EXPECT_EQ(ArchiveScans::Open(path, 7).error().code, ErrorCode::kNotFound);
  EXPECT_EQ(ArchiveScans::Open((dir / "none.db").string(), 1).error().code, ErrorCode::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));
}

}  // namespace
}  // namespace terramesh::rover
