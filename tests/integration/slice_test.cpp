// The first end-to-end slice: a real rover_server on a free loopback port, the real
// client (RoverLink over gRPC), a real SQLite file; the scan read back from the archive equals,
// point for point and bit for bit, what GetScan returned and what a direct LidarSimulator run of
// the same world seed, pose and noise seed gives.
#include <signal.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/sim/ground_world.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/rover_model.hpp"
#include "common/sim/world.hpp"
#include "db/archive.hpp"
#include "ground_app/link/acquire.hpp"
#include "ground_app/link/lease_keeper.hpp"
#include "ground_app/link/rover_link.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

bool SameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

void ExpectSamePoints(const Scan& a, const Scan& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(SameBits(a.points_scanner[i], b.points_scanner[i]))
        << what << ": point " << i << " " << a.points_scanner[i].transpose() << " vs "
        << b.points_scanner[i].transpose();
    ASSERT_EQ(a.row[i], b.row[i]) << what << ": point " << i;
    ASSERT_EQ(a.col[i], b.col[i]) << what << ": point " << i;
  }
  EXPECT_EQ(a.intensity, b.intensity) << what;
  EXPECT_EQ(a.time_offset_s, b.time_offset_s) << what;
  EXPECT_EQ(a.grid.rows, b.grid.rows) << what;
  EXPECT_EQ(a.grid.cols, b.grid.cols) << what;
  EXPECT_EQ(a.grid.azimuth_step_rad, b.grid.azimuth_step_rad) << what;
  EXPECT_EQ(a.acquisition_duration_s, b.acquisition_duration_s) << what;
}

class SliceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::TempDir("slice");
    std::string error;
    address_ = test::StartRoverServer(server_, {"--seed", "3", "--start-pose", "30,40,45"},
                                      (dir_ / "server.err").string(), &error);
    ASSERT_FALSE(address_.empty()) << error;
  }
  void TearDown() override {
    if (!server_.running()) return;
    server_.Signal(SIGTERM);
    EXPECT_EQ(server_.Wait(20.0), 0) << "rover_server did not stop cleanly on SIGTERM; stderr: "
                                     << test::ReadFile((dir_ / "server.err").string());
  }

  std::filesystem::path dir_;
  test::ChildProcess server_;
  std::string address_;
};

TEST_F(SliceTest, AcquireArchiveAndReadBackMatchGetScanAndTheSimulator) {
  auto link = ground::ConnectGrpc(address_);
  ASSERT_TRUE(link.ok()) << link.error().ToString();
  auto lease = ground::ScopedLease::Acquire(**link, "slice.lease");
  ASSERT_TRUE(lease.ok()) << lease.error().ToString();
  const std::string archive_path = (dir_ / "slice.db").string();
  auto archive = db::Archive::Open(archive_path);
  ASSERT_TRUE(archive.ok()) << archive.error().ToString();

  std::vector<double> scanning;
  std::vector<std::string> stages;
  auto result = ground::AcquireAndArchive(**link, *archive, (*lease)->token(), 0,
                                          [&](const ground::ProgressEvent& e) {
                                            if (e.stage == "scanning")
                                              scanning.push_back(e.fraction);
                                            if (stages.empty() || stages.back() != e.stage)
                                              stages.push_back(e.stage);
                                            return true;
                                          });
  ASSERT_TRUE(result.ok()) << result.error().ToString();
  // Real progress: many events, non-decreasing, ending at 1.
  ASSERT_GE(scanning.size(), 20u);
  for (size_t i = 1; i < scanning.size(); ++i) EXPECT_GE(scanning[i], scanning[i - 1]);
  EXPECT_DOUBLE_EQ(scanning.back(), 1.0);
  EXPECT_EQ(stages, (std::vector<std::string>{"scanning", "fetching", "archiving"}));
  const ScanStats& stats = result->report.stats;
  EXPECT_EQ(stats.scan_id, 1);
  EXPECT_GT(stats.points, 5000);
  EXPECT_NE(stats.points_crc32, 0u);
  EXPECT_EQ(result->points, stats.points);

  // GetScan again, in small chunks: the same scan.
  auto fetched = (*link)->GetScan(stats.scan_id, 4000);
  ASSERT_TRUE(fetched.ok()) << fetched.error().ToString();
  EXPECT_EQ(fetched->chunks, static_cast<int32_t>((stats.points + 3999) / 4000));
  // The archive, reopened from the file: the same scan, point for point.
  archive = db::Archive::Open(archive_path);
  ASSERT_TRUE(archive.ok());
  auto stored = archive->LoadScan(result->archive_id);
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  ExpectSamePoints(fetched->scan, *stored, "GetScan vs archive");
  auto info = archive->GetScan(result->archive_id);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->origin.origin, address_);
  EXPECT_EQ(info->origin.rover_scan_id, stats.scan_id);
  EXPECT_EQ(info->stats.points_crc32, stats.points_crc32);

  // A direct simulator run of the same world, pose and noise seed: the same scan, bit for bit.
  sim::WorldConfig world_config;
  world_config.seed = 3;
  auto world = sim::GenerateWorld(world_config);
  ASSERT_TRUE(world.ok()) << world.error().ToString();
  // The rover stands on its wheels (common/sim RoverModel on the world's ground) at the start
  // pose: x, y and yaw as asked, z, pitch and roll from the ground under its four wheels (within
  // a few cm / a degree of the footprint-plane estimate RoverPoseOnGround).
  const sim::WorldGround ground(*world);
  auto T_wheels =
      sim::RoverModel::PoseOnGround(ground, sim::RoverConfig{}, 30.0, 40.0, DegToRad(45.0));
  ASSERT_TRUE(T_wheels.ok()) << T_wheels.error().ToString();
  const Pose3 T_true = *T_wheels;
  EXPECT_LT((T_true.matrix() - result->report.T_map_base_true.matrix()).norm(), 1e-9);
  auto T_on_ground = sim::RoverPoseOnGround(*world, 30.0, 40.0, DegToRad(45.0));
  ASSERT_TRUE(T_on_ground.ok());
  EXPECT_NEAR(T_true.translation().z(), T_on_ground->translation().z(), 0.05);
  EXPECT_LT(RotationAngleBetween(T_true.rotation(), T_on_ground->rotation()), DegToRad(1.0));
  sim::LidarSimulator lidar(*world, sim::LidarConfig{});
  auto direct = lidar.AcquireFromBase(T_true, result->report.noise_seed);
  ASSERT_TRUE(direct.ok()) << direct.error().ToString();
  ExpectSamePoints(*direct, *stored, "simulator vs archive");
  ASSERT_TRUE(stored->T_map_scanner_true.has_value());
  EXPECT_LT((direct->T_map_scanner_true->matrix() - stored->T_map_scanner_true->matrix()).norm(),
            1e-9);

  // A second scan: a new id and noise seed, both listed by the rover.
  auto second = ground::AcquireAndArchive(**link, *archive, (*lease)->token(), 0, {});
  ASSERT_TRUE(second.ok()) << second.error().ToString();
  EXPECT_EQ(second->report.stats.scan_id, 2);
  EXPECT_NE(second->report.noise_seed, result->report.noise_seed);
  EXPECT_NE(second->report.stats.points_crc32, stats.points_crc32);
  auto listed = (*link)->ListScans();
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 2u);
  EXPECT_EQ((*listed)[1].scan_id, 2);
  EXPECT_EQ(*archive->ScanCount(), 2);
  EXPECT_TRUE(archive->IntegrityCheck().ok());
}

TEST_F(SliceTest, ARequestedNoiseSeedReproducesTheScan) {
  auto link = ground::ConnectGrpc(address_);
  ASSERT_TRUE(link.ok());
  auto lease = ground::ScopedLease::Acquire(**link, "slice.lease");
  ASSERT_TRUE(lease.ok()) << lease.error().ToString();
  auto a = (*link)->AcquireScan((*lease)->token(), 1234, {});
  auto b = (*link)->AcquireScan((*lease)->token(), 1234, {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->stats.scan_id, b->stats.scan_id);
  EXPECT_EQ(a->noise_seed, 1234u);
  EXPECT_EQ(a->stats.points_crc32, b->stats.points_crc32);
}

TEST_F(SliceTest, CancellingAScanKeepsNothing) {
  auto link = ground::ConnectGrpc(address_);
  ASSERT_TRUE(link.ok());
  auto lease = ground::ScopedLease::Acquire(**link, "slice.lease");
  ASSERT_TRUE(lease.ok()) << lease.error().ToString();
  int events = 0;
  auto cancelled = (*link)->AcquireScan((*lease)->token(), 0,
                                        [&](const ground::ProgressEvent&) { return ++events < 3; });
  ASSERT_FALSE(cancelled.ok());
  EXPECT_NE(cancelled.error().message.find("cancelled"), std::string::npos);
  // The rover keeps no partial scan, and takes the next one normally.
  auto listed = (*link)->ListScans();
  ASSERT_TRUE(listed.ok());
  EXPECT_TRUE(listed->empty());
  auto next = (*link)->AcquireScan((*lease)->token(), 0, {});
  ASSERT_TRUE(next.ok()) << next.error().ToString();
  auto fetched = (*link)->GetScan(next->stats.scan_id);
  EXPECT_TRUE(fetched.ok());
  auto unknown = (*link)->GetScan(999);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_NE(unknown.error().message.find("NOT_FOUND"), std::string::npos);
}

TEST(RoverServerProcessTest, APortInUseIsAClearErrorWithExitCode2) {
  const auto dir = test::TempDir("port_in_use");
  test::ChildProcess first;
  std::string error;
  const std::string address =
      test::StartRoverServer(first, {}, (dir / "first.err").string(), &error);
  ASSERT_FALSE(address.empty()) << error;
  const auto second =
      test::Run({(test::BinDir() / "rover_server").string(), "--listen", address}, 60.0);
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find("cannot listen on " + address), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("Address already in use"), std::string::npos) << second.err;
  EXPECT_EQ(second.out.find("listening"), std::string::npos) << second.out;
  first.Signal(SIGINT);
  EXPECT_EQ(first.Wait(20.0), 0);
}

TEST(RoverServerProcessTest, BadFlagsAndConfigFieldsAreNamedWithExitCode2) {
  const auto dir = test::TempDir("bad_config");
  const std::string bin = (test::BinDir() / "rover_server").string();
  auto bogus = test::Run({bin, "--bogus"});
  EXPECT_EQ(bogus.exit_code, 2);
  EXPECT_NE(bogus.err.find("--bogus"), std::string::npos) << bogus.err;

  auto pose = test::Run({bin, "--start-pose", "10,abc,0"});
  EXPECT_EQ(pose.exit_code, 2);
  EXPECT_NE(pose.err.find("'abc' is not a number"), std::string::npos) << pose.err;

  auto off_world = test::Run({bin, "--start-pose", "500,10,0"});
  EXPECT_EQ(off_world.exit_code, 2);
  EXPECT_NE(off_world.err.find("start_pose.x_m"), std::string::npos) << off_world.err;

  const std::string bad = (dir / "bad.yaml").string();
  { std::ofstream(bad) << "world:\n  seed: 4\nlidar:\n  azimuth_step_deg: fast\n"; }
  auto typed = test::Run({bin, "--config", bad});
  EXPECT_EQ(typed.exit_code, 2);
  EXPECT_NE(typed.err.find("lidar.azimuth_step_deg: expected a number, got 'fast'"),
            std::string::npos)
      << typed.err;
  EXPECT_NE(typed.err.find(bad), std::string::npos) << typed.err;

  const std::string unknown = (dir / "unknown.yaml").string();
  { std::ofstream(unknown) << "world:\n  sead: 4\n"; }
  auto key = test::Run({bin, "--config", unknown});
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_NE(key.err.find("world.sead: unknown key"), std::string::npos) << key.err;

  // Flags override the file; --print-config shows what is in force and exits 0.
  const std::string good = (dir / "good.yaml").string();
  { std::ofstream(good) << "world:\n  seed: 4\nstart_pose:\n  x_m: 50\n  y_m: 60\n"; }
  auto printed = test::Run({bin, "--config", good, "--seed", "9", "--print-config"});
  EXPECT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_NE(printed.out.find("seed: 9"), std::string::npos) << printed.out;
  EXPECT_NE(printed.out.find("x_m: 50"), std::string::npos) << printed.out;
  EXPECT_NE(printed.out.find("listen: 127.0.0.1:50051"), std::string::npos) << printed.out;
}

}  // namespace
}  // namespace terramesh
