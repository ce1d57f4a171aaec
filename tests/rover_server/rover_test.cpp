// The rover core and its Mapping service in-process, with a scripted LIDAR driver: unique ids,
// derived seeds, cancellation, a busy scanner, deadlines honoured mid-scan, chunked GetScan.
#include "rover_server/rover.hpp"

#include <atomic>
#include <future>
#include <thread>
#include <vector>

#include <grpcpp/create_channel.h>
#include <gtest/gtest.h>

#include "ground_app/link/rover_link.hpp"
#include "proto/convert/scan_chunks.hpp"
#include "rover_server/server.hpp"
#include "terramesh/v1/mapping.grpc.pb.h"

namespace terramesh::rover {
namespace {

// A LIDAR that returns one point per cell of a rows x cols grid, derived from the seed, and
// reports progress once per row; optionally slow, optionally held until released.
class ScriptedLidar final : public LidarDriver {
 public:
  ScriptedLidar(int32_t rows, int32_t cols) : rows_(rows), cols_(cols) {}
  Result<Scan> Acquire(const Pose3& T_map_base, uint64_t seed,
                       const std::function<bool(double)>& progress) override {
    started.store(true);
    if (hold.valid()) hold.wait();
    Scan scan;
    scan.grid = {rows_, cols_, -0.1, -0.1, 0.01, 0.01};
    for (int32_t r = 0; r < rows_; ++r) {
      if (row_delay.count() > 0) std::this_thread::sleep_for(row_delay);
      for (int32_t c = 0; c < cols_; ++c) {
        scan.points_scanner.emplace_back(static_cast<double>(seed % 1000) + r, c, 0.5);
        scan.row.push_back(r);
        scan.col.push_back(c);
      }
      rows_done.store(r + 1);
      if (progress && !progress(static_cast<double>(r + 1) / rows_)) {
        return FailedPrecondition("scan cancelled at row " + std::to_string(r));
      }
    }
    scan.T_map_scanner_true = T_map_base;
    scan.T_map_scanner_estimated = T_map_base;
    scan.source = "scripted";
    return scan;
  }
  Pose3 T_base_scanner() const override { return Pose3::Identity(); }
  std::string Describe() const override { return "scripted"; }

  std::chrono::milliseconds row_delay{0};
  std::shared_future<void> hold;
  std::atomic<bool> started{false};
  std::atomic<int32_t> rows_done{0};

 private:
  int32_t rows_, cols_;
};

struct Fixture {
  explicit Fixture(int32_t rows = 10, int32_t cols = 10, const RoverConfig& config = {}) {
    auto driver = std::make_unique<ScriptedLidar>(rows, cols);
    lidar = driver.get();
    rover = std::make_unique<Rover>(std::move(driver), MakePose2D(5.0, 6.0, 0.3), 77, config);
    auto g =
        rover->AcquireLease({"ops", api::Role::kOperator, api::AuthMethod::kInsecure}, "", false);
    EXPECT_TRUE(g.ok());
    if (g.ok()) lease = g->lease;
  }
  ScriptedLidar* lidar = nullptr;
  std::unique_ptr<Rover> rover;
  Lease lease;
};

TEST(RoverTest, IdsAreUniqueAndSeedsDerivedPerScan) {
  Fixture f;
  auto a = f.rover->AcquireScan(f.lease, 0, {});
  auto b = f.rover->AcquireScan(f.lease, 0, {});
  auto c = f.rover->AcquireScan(f.lease, 99, {});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->stats.scan_id, 1);
  EXPECT_EQ(b->stats.scan_id, 2);
  EXPECT_EQ(c->stats.scan_id, 3);
  EXPECT_EQ(a->noise_seed, Rover::DerivedNoiseSeed(77, 1));
  EXPECT_EQ(b->noise_seed, Rover::DerivedNoiseSeed(77, 2));
  EXPECT_NE(a->noise_seed, b->noise_seed);
  EXPECT_EQ(c->noise_seed, 99u);
  EXPECT_NE(Rover::DerivedNoiseSeed(78, 1), a->noise_seed);
  EXPECT_EQ(a->stats.points, 100);
  EXPECT_EQ(a->stats.points_crc32, proto::ScanPointsCrc32(*a->scan));
  EXPECT_EQ(a->T_map_base.translation(), Eigen::Vector3d(5.0, 6.0, 0.0));
  EXPECT_EQ(f.rover->ListScans().size(), 3u);
  EXPECT_EQ(f.rover->GetScan(2)->stats.points_crc32, b->stats.points_crc32);
  EXPECT_EQ(f.rover->GetScan(4).error().code, ErrorCode::kNotFound);
}

TEST(RoverTest, ACancelledScanIsNotKept) {
  Fixture f;
  int calls = 0;
  auto cancelled = f.rover->AcquireScan(f.lease, 0, [&](double) { return ++calls < 4; });
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(f.lidar->rows_done.load(), 4);
  EXPECT_TRUE(f.rover->ListScans().empty());
  auto next = f.rover->AcquireScan(f.lease, 0, {});
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next->stats.scan_id, 2);  // id 1 went to the cancelled scan and is never reused
}

TEST(RoverTest, ASecondScanWhileOneRunsIsRefused) {
  Fixture f;
  std::promise<void> release;
  f.lidar->hold = release.get_future().share();
  auto first = std::async(std::launch::async, [&] { return f.rover->AcquireScan(f.lease, 0, {}); });
  while (!f.lidar->started.load()) std::this_thread::yield();
  auto second = f.rover->AcquireScan(f.lease, 0, {});
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(second.error().message.find("SCANNING"), std::string::npos);
  release.set_value();
  auto done = first.get();
  ASSERT_TRUE(done.ok());
  EXPECT_EQ(done->stats.scan_id, 1);
}

TEST(RoverTest, KeptScansAreEvictedOldestFirstWithinTheByteBudget) {
  RoverConfig config;
  config.store_max_bytes = 4u << 20;  // 4 MiB: about four 300 x 100 scans of ~0.9 MiB
  Fixture f(300, 100, config);
  std::vector<int64_t> ids;
  for (int i = 0; i < 20; ++i) {
    auto s = f.rover->AcquireScan(f.lease, 0, {});
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    ids.push_back(s->stats.scan_id);
  }
  const auto kept = f.rover->ListScans();
  size_t bytes = 0;
  for (const KeptScan& k : kept) bytes += k.bytes;
  EXPECT_LE(bytes, config.store_max_bytes);
  EXPECT_GE(kept.size(), 3u);
  EXPECT_LT(kept.size(), 20u);
  EXPECT_EQ(kept.back().stats.scan_id, ids.back());  // the newest stays
  // An evicted scan says so; an id never given is plainly unknown.
  auto evicted = f.rover->GetScan(ids.front());
  ASSERT_FALSE(evicted.ok());
  EXPECT_EQ(evicted.error().code, ErrorCode::kNotFound);
  EXPECT_NE(evicted.error().message.find("evicted"), std::string::npos) << evicted.error().message;
  auto unknown = f.rover->GetScan(999);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message.find("evicted"), std::string::npos);
}

TEST(RoverTest, ScanningNeedsTheCurrentLease) {
  Fixture f;
  auto none = f.rover->AcquireScan(Lease{}, 0, {});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no lease given"), std::string::npos);
  Lease forged = f.lease;
  forged.id[0] = forged.id[0] == 'a' ? 'b' : 'a';
  EXPECT_FALSE(f.rover->AcquireScan(forged, 0, {}).ok());
  EXPECT_TRUE(f.rover->ListScans().empty());
  EXPECT_TRUE(f.rover->AcquireScan(f.lease, 0, {}).ok());
}

class MappingServiceTest : public ::testing::Test {
 protected:
  void Start(int32_t rows, int32_t cols) {
    fixture_ = std::make_unique<Fixture>(rows, cols);
    auto server = StartServer("127.0.0.1:0", *fixture_->rover);
    ASSERT_TRUE(server.ok()) << server.error().ToString();
    server_ = std::move(server).value();
    channel_ = grpc::CreateChannel(server_.address, grpc::InsecureChannelCredentials());
    stub_ = v1::Mapping::NewStub(channel_);
  }
  void TearDown() override {
    if (server_.server) server_.server->Shutdown();
  }
  std::unique_ptr<Fixture> fixture_;
  RunningServer server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Mapping::Stub> stub_;
};

TEST_F(MappingServiceTest, TheDeadlineStopsTheScanMidway) {
  Start(100, 10);
  fixture_->lidar->row_delay = std::chrono::milliseconds(20);  // 2 s for the whole scan
  v1::AcquireScanRequest request;
  request.mutable_lease()->set_lease_id(fixture_->lease.id);
  request.mutable_lease()->set_epoch(fixture_->lease.epoch);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  auto reader = stub_->AcquireScan(&context, request);
  v1::AcquireScanResponse msg;
  int progress = 0;
  while (reader->Read(&msg)) progress += msg.has_progress() ? 1 : 0;
  const grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_GT(progress, 0);
  // The rover stops scanning soon after: it does not run the remaining rows.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(fixture_->lidar->rows_done.load(), 60);
  EXPECT_TRUE(fixture_->rover->ListScans().empty());
}

TEST_F(MappingServiceTest, GetScanChunksAndErrors) {
  Start(300, 250);  // 75000 points: two chunks at the maximum chunk size
  auto link = ground::ConnectGrpc(server_.address);
  ASSERT_TRUE(link.ok());
  // The fixture's rover holds its own lease; a link takes the lease under its own name once it
  // is free.
  ASSERT_TRUE(fixture_->rover->ReturnLease(fixture_->lease).ok());
  auto lease = (*link)->AcquireLease("t.lease");
  ASSERT_TRUE(lease.ok()) << lease.error().ToString();
  int events = 0;
  auto report = (*link)->AcquireScan(*lease, 0, [&](const ground::ProgressEvent& e) {
    EXPECT_EQ(e.stage, "scanning");
    ++events;
    return true;
  });
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  EXPECT_EQ(events, 101);  // one per percent reached: 300 rows reach buckets 0..100
  EXPECT_EQ(report->stats.points, 75000);
  auto whole = (*link)->GetScan(report->stats.scan_id, proto::kMaxPointsPerChunk);
  ASSERT_TRUE(whole.ok()) << whole.error().ToString();
  EXPECT_EQ(whole->chunks, 2);
  auto by_default = (*link)->GetScan(report->stats.scan_id);
  ASSERT_TRUE(by_default.ok());
  EXPECT_EQ(by_default->chunks, 3);  // 32768 points per chunk
  EXPECT_EQ(by_default->scan.points_scanner, whole->scan.points_scanner);

  auto too_big = (*link)->GetScan(report->stats.scan_id, proto::kMaxPointsPerChunk + 1);
  ASSERT_FALSE(too_big.ok());
  EXPECT_EQ(too_big.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(too_big.error().message.find("max_points_per_chunk"), std::string::npos);
  auto missing = (*link)->GetScan(17);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("scan_id"), std::string::npos);
}

TEST(ServerTest, TwoServersCannotShareAPort) {
  Fixture a, b;
  auto first = StartServer("127.0.0.1:0", *a.rover);
  ASSERT_TRUE(first.ok());
  auto second = StartServer(first->address, *b.rover);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("Address already in use"), std::string::npos)
      << second.error().message;
  first->server->Shutdown();
}

}  // namespace
}  // namespace terramesh::rover
