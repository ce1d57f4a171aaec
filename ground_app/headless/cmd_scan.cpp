// `ground_app scan ...`: scans from a rover or from the simulator.
//   scan acquire --server ADDR --archive FILE.db [--noise-seed N] [--timeout S]
//                [--connect-timeout S] [--json]
//   scan simulate --seed N --pose x,y,yaw --step DEG --out FILE.ply [--noise-seed N] [--json]
#include <chrono>
#include <iomanip>
#include <memory>
#include <ostream>

#include "common/io/scan_io.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "db/archive.hpp"
#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/json_util.hpp"
#include "ground_app/headless/link_options.hpp"
#include "ground_app/link/acquire.hpp"
#include "ground_app/link/lease_keeper.hpp"
#include "ground_app/link/rover_link.hpp"

namespace terramesh::ground {
namespace {

struct ScanAcquireOptions {
  LinkCredentialFlags link;
  std::string server;
  std::string archive;
  uint64_t noise_seed = 0;
  double timeout_s = 300.0;
  double connect_timeout_s = 5.0;
  bool json = false;
};

void RunScanAcquire(const ScanAcquireOptions& o, CommandContext& ctx) {
  // Connect first (no archive file is created for an unreachable rover), then open the archive
  // before the scan is taken (a bad archive costs no scan).
  GrpcLinkOptions link_options;
  link_options.call_timeout_s = o.timeout_s;
  link_options.connect_timeout_s = o.connect_timeout_s;
  auto credentials = ResolveLinkCredentials(o.link);
  if (!credentials.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, credentials.error());
    return;
  }
  link_options.credentials = *credentials;
  auto link = ConnectGrpc(o.server, link_options);
  if (!link.ok()) {
    ctx.Fail(o.json, ExitCodeFor(link.error()), link.error());
    return;
  }
  auto archive = db::Archive::Open(o.archive);
  if (!archive.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, archive.error());
    return;
  }
  // Scanning needs the motion lease: held for this command, returned at its end.
  auto lease = ScopedLease::Acquire(**link, "scan-acquire." + RandomRequestSuffix());
  if (!lease.ok()) {
    ctx.Fail(o.json, ExitCodeFor(lease.error()), lease.error());
    return;
  }
  auto result = AcquireAndArchive(**link, *archive, (*lease)->token(), o.noise_seed,
                                  [&](const ProgressEvent& e) {
                                    ctx.Progress(o.json, e.fraction, e.stage);
                                    return true;
                                  });
  ctx.EndProgress(o.json);
  if (!result.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, result.error());
    return;
  }
  const ScanStats& s = result->report.stats;
  if (o.json) {
    nlohmann::json scan = StatsJson(s);
    scan["archive_id"] = result->archive_id;
    scan["rover_scan_id"] = s.scan_id;
    scan["noise_seed"] = result->report.noise_seed;
    scan["t_map_base_true"] = PoseJson(result->report.T_map_base_true);
    ctx.EmitJson({{"server", o.server},
                  {"archive", o.archive},
                  {"scan", std::move(scan)},
                  {"chunks", result->chunks},
                  {"rover_compute_s", result->report.compute_s},
                  {"acquire_s", result->acquire_s},
                  {"fetch_s", result->fetch_s}});
    return;
  }
  const Eigen::Vector3d t = result->report.T_map_base_true.translation();
  *ctx.out << "scan " << s.scan_id << " from " << o.server << ": " << s.points << " points ("
           << s.grid.rows << " x " << s.grid.cols << " grid), scan time " << std::fixed
           << std::setprecision(1) << s.acquisition_duration_s << " s, rover at ("
           << std::setprecision(2) << t.x() << ", " << t.y() << ", " << t.z() << ") m\n"
           << "archived as scan " << result->archive_id << " in " << o.archive << " ("
           << result->chunks << (result->chunks == 1 ? " chunk" : " chunks")
           << ", CRC-32 verified, " << std::setprecision(2) << result->acquire_s + result->fetch_s
           << " s)\n";
}

struct ScanSimulateOptions {
  uint64_t seed = 1;
  std::string pose = "20,20,0";
  double step_deg = 0.26;
  std::string out;
  uint64_t noise_seed = 1;
  bool json = false;
};

void RunScanSimulate(const ScanSimulateOptions& o, CommandContext& ctx) {
  auto pose = ParsePose2D(o.pose, "--pose");
  if (!pose.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, pose.error());
    return;
  }
  if (!(o.step_deg > 0.0) || o.step_deg > 40.0) {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument("--step: " + std::to_string(o.step_deg) + " deg must be in (0, 40]"));
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  sim::WorldConfig world_config;
  world_config.seed = o.seed;
  ctx.Progress(o.json, 0.0, "world");
  auto world = sim::GenerateWorld(world_config);
  if (!world.ok()) {
    ctx.Fail(o.json, ExitCodeFor(world.error()), world.error());
    return;
  }
  const auto& [x_m, y_m, yaw_deg] = *pose;
  auto T_map_base = sim::RoverPoseOnGround(*world, x_m, y_m, DegToRad(yaw_deg));
  if (!T_map_base.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument("--pose " + o.pose + ": " + T_map_base.error().message));
    return;
  }
  sim::LidarConfig lidar_config;
  lidar_config.azimuth_step_rad = DegToRad(o.step_deg);
  lidar_config.elevation_step_rad = DegToRad(o.step_deg);
  auto lidar = sim::LidarSimulator::Create(*world, lidar_config);
  if (!lidar.ok()) {
    ctx.Fail(o.json, ExitCodeFor(lidar.error()), lidar.error());
    return;
  }
  double last_reported = -1.0;
  auto scan = lidar->AcquireFromBase(*T_map_base, o.noise_seed, [&](double f) {
    if (f - last_reported >= 0.01 || (f >= 1.0 && last_reported < 1.0)) {
      ctx.Progress(o.json, f, "scanning");
      last_reported = f;
    }
    return true;
  });
  ctx.EndProgress(o.json);
  if (!scan.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, scan.error());
    return;
  }
  if (Status s = io::WriteScan(o.out, *scan); !s.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, s.error());
    return;
  }
  const double compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ScanStats stats = StatsOf(*scan);
  if (o.json) {
    nlohmann::json j = StatsJson(stats);
    j["world_seed"] = o.seed;
    j["noise_seed"] = o.noise_seed;
    j["t_map_base_true"] = PoseJson(*T_map_base);
    ctx.EmitJson({{"out", o.out}, {"scan", std::move(j)}, {"compute_s", compute_s}});
    return;
  }
  *ctx.out << "simulated scan (world seed " << o.seed << ", pose " << o.pose << ", step "
           << o.step_deg << " deg): " << stats.points << " points (" << stats.grid.rows << " x "
           << stats.grid.cols << " grid), scan time " << std::fixed << std::setprecision(1)
           << stats.acquisition_duration_s << " s -> " << o.out << "\n";
}

}  // namespace

void AddScanCommands(CLI::App& app, CommandContext& ctx) {
  auto* group = app.add_subcommand("scan", "take, fetch and simulate LIDAR scans");
  group->require_subcommand(1);

  auto a = std::make_shared<ScanAcquireOptions>();
  auto* acquire = group->add_subcommand(
      "acquire", "take a scan on the rover, fetch it (CRC-checked) and archive it");
  acquire->add_option("--server", a->server, "rover server HOST:PORT")->required();
  acquire->add_option("--archive", a->archive, "archive file (.db), created if missing")
      ->required();
  acquire->add_option("--noise-seed", a->noise_seed, "range-noise seed (0: the rover chooses)");
  acquire->add_option("--timeout", a->timeout_s, "deadline of each call, s")
      ->check(CLI::PositiveNumber);
  acquire
      ->add_option("--connect-timeout", a->connect_timeout_s,
                   "how long to wait for the rover to answer, s")
      ->check(CLI::PositiveNumber);
  acquire->add_flag("--json", a->json, "NDJSON progress events, then the result");
  AddLinkCredentialOptions(acquire, a->link);
  acquire->callback([a, &ctx] { RunScanAcquire(*a, ctx); });

  auto s = std::make_shared<ScanSimulateOptions>();
  auto* simulate = group->add_subcommand(
      "simulate", "simulate a scan offline on a generated world and write it to a file");
  simulate->add_option("--seed", s->seed, "world seed")->required();
  simulate->add_option("--pose", s->pose, "rover pose x,y,yaw (m, m, deg) in the map frame")
      ->required();
  simulate->add_option("--step", s->step_deg, "angular step on both axes, deg")->required();
  simulate->add_option("--out", s->out, "output scan file (.ply or .xyz)")->required();
  simulate->add_option("--noise-seed", s->noise_seed, "range-noise seed")->capture_default_str();
  simulate->add_flag("--json", s->json, "NDJSON progress events, then the result");
  simulate->callback([s, &ctx] { RunScanSimulate(*s, ctx); });
}

}  // namespace terramesh::ground
