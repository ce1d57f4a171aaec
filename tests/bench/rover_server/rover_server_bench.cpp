// The rover server's speed (docs/bench/rover_server.md), each against its baseline in the same
// run:
//   - telemetry at 50 Hz to 1 and 8 gRPC clients (and 8 with one that never reads): the latency
//     from the sample's wall time to its arrival, percentiles; the baseline is the same fan-out
//     through TelemetryHub alone, without gRPC;
//   - a 1M-point scan streamed by GetScan over loopback (MB/s of wire bytes); the baseline is
//     building and serializing the same chunks with no network;
//   - PlanPath round trips over gRPC on the rover's composite map (> 100k triangles); the baseline
//     is planning::Planner::Plan on the same mesh and profile, in-process;
//   - the cost of the trust model: GetStatus and PlanPath round trips and 50 Hz telemetry to 8
//     clients over mTLS (client certificates checked per call, the access table, the audit)
//     against the same over an insecure channel, in the same run (arg 1 = mTLS).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include "common/core/check.hpp"
#include "common/planning/cost_function.hpp"
#include "common/planning/planner.hpp"
#include "ground_app/model/certificates.hpp"
#include "proto/convert/scan_chunks.hpp"
#include "rover_server/config.hpp"
#include "rover_server/server.hpp"
#include "rover_server/sim_rover.hpp"
#include "rover_server/telemetry_hub.hpp"
#include "terramesh/v1/mapping.grpc.pb.h"
#include "terramesh/v1/planning.grpc.pb.h"
#include "terramesh/v1/rover.grpc.pb.h"

namespace terramesh::rover {
namespace {

int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  return v[i];
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One simulated rover served in-process on a free loopback port, shared by the benchmarks: over
// an insecure channel, or over mTLS with a team made by the product's certificate code.
struct Served {
  explicit Served(bool secure) {
    RoverServerConfig config;
    config.link_timeout_s = 600.0;
    config.lease_timeout_s = 3600.0;
    auto built = BuildSimulatedRover(config);
    TM_CHECK(built.ok()) << built.error().ToString();
    sim = std::move(built).value();
    AuthConfig auth;
    if (secure) {
      certs = (std::filesystem::temp_directory_path() /
               ("tm_bench_certs_" + std::to_string(::getpid())))
                  .string();
      std::filesystem::remove_all(certs);
      ground::CertsInitOptions team;
      team.dir = certs;
      team.operators = {"bench"};
      auto made = ground::InitCertificates(team);
      TM_CHECK(made.ok()) << made.error().ToString();
      auth.tls_dir = certs;
    }
    auto s = StartServer("127.0.0.1:0", *sim->rover, auth);
    TM_CHECK(s.ok()) << s.error().ToString();
    server = std::move(s).value();
    auto g = sim->rover->AcquireLease({"bench", api::Role::kOperator, api::AuthMethod::kInsecure},
                                      "", false);
    TM_CHECK(g.ok()) << g.error().ToString();
    lease.set_lease_id(g->lease.id);
    lease.set_epoch(g->lease.epoch);
  }
  std::shared_ptr<grpc::Channel> Channel(const grpc::ChannelArguments& args = {}) const {
    if (certs.empty()) {
      return grpc::CreateCustomChannel(server.address, grpc::InsecureChannelCredentials(), args);
    }
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = ReadAll(certs + "/ca.pem");
    o.pem_cert_chain = ReadAll(certs + "/bench.pem");
    o.pem_private_key = ReadAll(certs + "/bench.key");
    return grpc::CreateCustomChannel(server.address, grpc::SslCredentials(o), args);
  }
  std::unique_ptr<SimulatedRover> sim;
  RunningServer server;
  std::string certs;  // empty: insecure
  v1::LeaseToken lease;
};

Served& SharedServer(bool secure = false) {
  static Served* insecure = new Served(false);  // live for the process
  static Served* mtls = new Served(true);
  return secure ? *mtls : *insecure;
}

void SetLatencyCounters(benchmark::State& state, const std::vector<double>& latency_ms,
                        double samples_per_client_s) {
  state.counters["p50_ms"] = Percentile(latency_ms, 0.50);
  state.counters["p90_ms"] = Percentile(latency_ms, 0.90);
  state.counters["p99_ms"] = Percentile(latency_ms, 0.99);
  state.counters["max_ms"] = Percentile(latency_ms, 1.0);
  state.counters["rate_hz_per_client"] = samples_per_client_s;
}

// Telemetry to N gRPC clients for 2 s at 50 Hz; arg 1 = 1 adds one more client that never reads.
void BM_TelemetryGrpc(benchmark::State& state) {
  Served& served = SharedServer(state.range(2) != 0);
  const int clients = static_cast<int>(state.range(0));
  const bool stuck_client = state.range(1) != 0;
  constexpr double kSeconds = 2.0;
  std::vector<double> latency_ms;
  double rate = 0.0;
  int64_t dropped = 0;
  for (auto _ : state) {
    std::vector<std::thread> threads;
    std::vector<std::vector<double>> per(static_cast<size_t>(clients));
    std::vector<int64_t> counts(static_cast<size_t>(clients), 0);
    std::atomic<int64_t> drops{0};
    std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
    auto channel = served.Channel();
    auto stub = v1::Rover::NewStub(channel);
    // The stuck client has its own connection (a channel argument makes it distinct), so only
    // its flow-control window fills up.
    grpc::ChannelArguments own_args;
    own_args.SetInt("terramesh.bench.stuck", 1);
    auto own = served.Channel(own_args);
    auto stuck_stub = v1::Rover::NewStub(own);
    std::unique_ptr<grpc::ClientContext> stuck_ctx;
    std::unique_ptr<grpc::ClientReader<v1::Telemetry>> stuck_reader;
    if (stuck_client) {
      stuck_ctx = std::make_unique<grpc::ClientContext>();
      v1::StreamTelemetryRequest req;
      req.set_rate_hz(50);
      stuck_reader = stuck_stub->StreamTelemetry(stuck_ctx.get(), req);
    }
    for (int c = 0; c < clients; ++c) {
      contexts.push_back(std::make_unique<grpc::ClientContext>());
      contexts.back()->set_deadline(std::chrono::system_clock::now() +
                                    std::chrono::milliseconds(static_cast<int>(kSeconds * 1000)));
      threads.emplace_back([&, c] {
        v1::StreamTelemetryRequest req;
        req.set_rate_hz(50);
        auto reader = stub->StreamTelemetry(contexts[static_cast<size_t>(c)].get(), req);
        v1::Telemetry t;
        int64_t last_dropped = 0;
        while (reader->Read(&t)) {
          per[static_cast<size_t>(c)].push_back(1e-6 *
                                                static_cast<double>(WallNs() - t.wall_unix_ns()));
          ++counts[static_cast<size_t>(c)];
          last_dropped = t.dropped();
        }
        drops += last_dropped;
        reader->Finish();
      });
    }
    for (auto& t : threads) t.join();
    if (stuck_ctx) stuck_ctx->TryCancel();
    latency_ms.clear();
    int64_t total = 0;
    for (size_t c = 0; c < per.size(); ++c) {
      latency_ms.insert(latency_ms.end(), per[c].begin(), per[c].end());
      total += counts[c];
    }
    rate = static_cast<double>(total) / clients / kSeconds;
    dropped = drops.load();
  }
  SetLatencyCounters(state, latency_ms, rate);
  state.counters["dropped_by_readers"] = static_cast<double>(dropped);
}
BENCHMARK(BM_TelemetryGrpc)
    ->Args({1, 0, 0})
    ->Args({8, 0, 0})
    ->Args({8, 1, 0})
    ->Args({8, 0, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The baseline: the same fan-out to 8 in-process readers through TelemetryHub, no gRPC.
void BM_TelemetryHubOnly(benchmark::State& state) {
  constexpr double kSeconds = 2.0;
  std::vector<double> latency_ms;
  double rate = 0.0;
  for (auto _ : state) {
    TelemetryHub hub;
    std::vector<std::shared_ptr<TelemetryHub::Subscription>> subs;
    for (int c = 0; c < 8; ++c) subs.push_back(hub.Subscribe(50.0, 16));
    std::atomic<bool> run{true};
    std::vector<std::vector<double>> per(8);
    std::vector<std::thread> readers;
    for (int c = 0; c < 8; ++c) {
      readers.emplace_back([&, c] {
        while (run.load()) {
          if (auto s = subs[static_cast<size_t>(c)]->Pop(std::chrono::milliseconds(50))) {
            per[static_cast<size_t>(c)].push_back(
                1e-6 * static_cast<double>(WallNs() - ToUnixNanos(s->wall)));
          }
        }
      });
    }
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<int>(kSeconds * 1000));
    auto next = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < end) {
      TelemetrySample s;
      s.wall = Now();
      hub.Publish(s);
      next += std::chrono::milliseconds(20);
      std::this_thread::sleep_until(next);
    }
    run = false;
    for (auto& r : readers) r.join();
    latency_ms.clear();
    size_t total = 0;
    for (auto& p : per) {
      latency_ms.insert(latency_ms.end(), p.begin(), p.end());
      total += p.size();
    }
    rate = static_cast<double>(total) / 8 / kSeconds;
  }
  SetLatencyCounters(state, latency_ms, rate);
}
BENCHMARK(BM_TelemetryHubOnly)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// A LIDAR that returns a fixed 1000 x 1000 raster (1M points) at once.
class MillionPointLidar final : public LidarDriver {
 public:
  Result<Scan> Acquire(const Pose3&, uint64_t seed,
                       const std::function<bool(double)>& progress) override {
    Scan scan;
    scan.grid = {1000, 1000, -0.35, -0.35, 0.0007, 0.0007};
    scan.points_scanner.reserve(1000000);
    for (int32_t r = 0; r < 1000; ++r) {
      for (int32_t c = 0; c < 1000; ++c) {
        const double range =
            10.0 + 0.001 * static_cast<double>((seed + static_cast<uint64_t>(r * 7 + c)) % 997);
        scan.points_scanner.emplace_back(range, 0.0007 * (c - 500) * range,
                                         0.0007 * (r - 500) * range);
        scan.row.push_back(r);
        scan.col.push_back(c);
      }
      if (progress && !progress((r + 1) / 1000.0)) return FailedPrecondition("cancelled");
    }
    return scan;
  }
  Pose3 T_base_scanner() const override { return Pose3::Identity(); }
  std::string Describe() const override { return "1M-point raster"; }
};

struct ScanServed {
  ScanServed() : rover(std::make_unique<MillionPointLidar>(), Pose3::Identity(), 1) {
    auto kept = rover.AcquireScan(7, {});
    TM_CHECK(kept.ok());
    scan_id = kept->stats.scan_id;
    auto s = StartServer("127.0.0.1:0", rover);
    TM_CHECK(s.ok()) << s.error().ToString();
    server = std::move(s).value();
  }
  Rover rover;
  int64_t scan_id = 0;
  RunningServer server;
};

ScanServed& SharedScanServer() {
  static ScanServed* served = new ScanServed();
  return *served;
}

void BM_GetScan1MPoints(benchmark::State& state) {
  ScanServed& served = SharedScanServer();
  auto channel = grpc::CreateChannel(served.server.address, grpc::InsecureChannelCredentials());
  auto stub = v1::Mapping::NewStub(channel);
  int64_t bytes = 0, points = 0;
  for (auto _ : state) {
    grpc::ClientContext ctx;
    v1::GetScanRequest req;
    req.set_scan_id(served.scan_id);
    req.set_max_points_per_chunk(static_cast<int32_t>(state.range(0)));
    auto reader = stub->GetScan(&ctx, req);
    v1::ScanChunk chunk;
    while (reader->Read(&chunk)) {
      bytes += static_cast<int64_t>(chunk.ByteSizeLong());
      points += chunk.x_m_size();
    }
    TM_CHECK(reader->Finish().ok());
  }
  state.SetBytesProcessed(bytes);
  state.counters["points"] =
      benchmark::Counter(static_cast<double>(points) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_GetScan1MPoints)->Arg(32768)->Arg(65536)->Unit(benchmark::kMillisecond)->UseRealTime();

// The baseline: the same chunks built and serialized with no network.
void BM_SerializeScan1MPoints(benchmark::State& state) {
  ScanServed& served = SharedScanServer();
  auto kept = served.rover.GetScan(served.scan_id);
  TM_CHECK(kept.ok());
  const int32_t per = static_cast<int32_t>(state.range(0));
  const int32_t count = proto::ChunkCount(static_cast<int64_t>(kept->scan->size()), per);
  int64_t bytes = 0;
  std::string wire;
  v1::ScanChunk chunk;
  for (auto _ : state) {
    for (int32_t k = 0; k < count; ++k) {
      proto::FillScanChunk(*kept->scan, kept->stats, k, per, &chunk);
      chunk.SerializeToString(&wire);
      bytes += static_cast<int64_t>(wire.size());
    }
  }
  state.SetBytesProcessed(bytes);
}
BENCHMARK(BM_SerializeScan1MPoints)
    ->Arg(32768)
    ->Arg(65536)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

constexpr double kGoalDx = 60.0;

void BM_PlanPathGrpc(benchmark::State& state) {
  Served& served = SharedServer(state.range(0) != 0);
  auto channel = served.Channel();
  auto stub = v1::Planning::NewStub(channel);
  const Pose3 start = served.sim->rover->Pose().T_map_base;
  int64_t faces = 0;
  auto plan_once = [&] {
    grpc::ClientContext ctx;
    v1::PlanPathRequest req;
    req.set_goal_x_m(start.translation().x() + kGoalDx);
    req.set_goal_y_m(start.translation().y() + 1.0);
    req.set_cost_function("distance_slope");
    *req.mutable_lease() = served.lease;
    v1::Plan plan;
    const grpc::Status s = stub->PlanPath(&ctx, req, &plan);
    TM_CHECK(s.ok()) << s.error_message();
    faces = plan.map_faces();
  };
  plan_once();  // the planner over this map version is built on the first plan
  for (auto _ : state) plan_once();
  state.counters["map_faces"] = static_cast<double>(faces);
}
BENCHMARK(BM_PlanPathGrpc)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// GetStatus round trips, one after another on one channel: the per-call cost of the trust model
// (arg 1: mTLS, a certificate principal checked per call; 0: an insecure channel).
void BM_GetStatusGrpc(benchmark::State& state) {
  Served& served = SharedServer(state.range(0) != 0);
  auto channel = served.Channel();
  auto stub = v1::Rover::NewStub(channel);
  std::vector<double> rtt_us;
  auto once = [&] {
    grpc::ClientContext ctx;
    v1::RoverStatus status;
    const auto t0 = std::chrono::steady_clock::now();
    const grpc::Status s = stub->GetStatus(&ctx, v1::GetStatusRequest(), &status);
    rtt_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    TM_CHECK(s.ok()) << s.error_message();
  };
  for (int i = 0; i < 50; ++i) once();  // the connection and the certificate cache are warm
  rtt_us.clear();
  for (auto _ : state) once();
  state.counters["p50_us"] = Percentile(rtt_us, 0.50);
  state.counters["p99_us"] = Percentile(rtt_us, 0.99);
}
BENCHMARK(BM_GetStatusGrpc)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The baseline: the planner alone on the same composite mesh, profile and request.
void BM_PlannerInProcess(benchmark::State& state) {
  Served& served = SharedServer();
  auto mesh = served.sim->rover->CompositeMesh();
  TM_CHECK(mesh.ok());
  auto planner = planning::Planner::Create(mesh->first);
  TM_CHECK(planner.ok());
  auto profile = planning::MakeCostProfile("distance_slope");
  TM_CHECK(profile.ok());
  const Pose3 start = served.sim->rover->Pose().T_map_base;
  planning::PlanRequest req;
  req.start_x_m = start.translation().x();
  req.start_y_m = start.translation().y();
  req.goal_x_m = start.translation().x() + kGoalDx;
  req.goal_y_m = start.translation().y() + 1.0;
  for (auto _ : state) {
    auto plan = planner->Plan(*profile, req);
    TM_CHECK(plan.ok()) << plan.error().ToString();
    benchmark::DoNotOptimize(plan);
  }
  state.counters["map_faces"] = static_cast<double>(planner->graph().face_count());
}
BENCHMARK(BM_PlannerInProcess)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace terramesh::rover

BENCHMARK_MAIN();
