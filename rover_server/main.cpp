// rover_server: the rover side, headless (docs/api.md, "rover_server"). Prints
// "rover_server listening on HOST:PORT" as its first stdout line once it serves; logs go to
// stderr. Exit codes: 0 after SIGINT/SIGTERM, 1 on a runtime failure, 2 for a bad flag, a bad
// config field or an address it cannot listen on.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "rover_server/config.hpp"
#include "rover_server/service/server.hpp"
#include "rover_server/sim_rover.hpp"

namespace {

int Fail(int code, const std::string& message) {
  std::cerr << "rover_server: " << message << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using terramesh::rover::RoverServerConfig;
  // Block the shutdown signals before gRPC starts its threads; a dedicated thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  spdlog::set_default_logger(spdlog::stderr_color_mt("rover_server"));

  CLI::App app{"Terramesh rover server: the rover's gRPC API on a simulated world"};
  app.set_version_flag("--version", "terramesh rover_server 0.1 (API terramesh.v1)");
  std::string config_file, listen, start_pose;
  uint64_t seed = 0;
  bool print_config = false;
  app.add_option("--config", config_file, "YAML config file (flags override it)")
      ->check(CLI::ExistingFile);
  app.add_option("--listen", listen,
                 "HOST:PORT to listen on (default 127.0.0.1:50051; port 0 "
                 "picks a free one and prints it)");
  bool sim_flag = true;
  app.add_flag("--sim", sim_flag, "run on the built-in simulated world (the default)");
  auto* seed_opt = app.add_option("--seed", seed, "world seed");
  app.add_option("--start-pose", start_pose, "start pose x,y,yaw (m, m, deg) in the map frame");
  double time_scale = 0.0;
  auto* time_scale_opt = app.add_option(
      "--time-scale", time_scale,
      "with --clock wall: rover (simulated) seconds per wall second, e.g. 20 to drive 20x faster "
      "than real time");
  std::string clock;
  app.add_option("--clock", clock,
                 "rover time: lockstep (default: advances only by the steps an activity owes, as "
                 "fast as the machine allows, the same in every run) or wall (paced at "
                 "--time-scale)")
      ->check(CLI::IsMember({"lockstep", "wall"}));
  std::string scans_dir, world_file;
  app.add_option("--scans", scans_dir, "replay recorded scans (PLY/XYZ with poses) from DIR")
      ->check(CLI::ExistingDirectory);
  std::string replay_archive;
  int64_t replay_mission = 0;
  app.add_option("--replay", replay_archive,
                 "serve an archived mission's scans, in order, with their archived poses (the "
                 "rover starts at the first; drive and motion sensors stay simulated)");
  auto* replay_mission_opt =
      app.add_option("--replay-mission", replay_mission,
                     "the archived mission --replay serves (default: the archive's only mission)");
  app.add_option("--world", world_file, "drive on this DEM raster (GeoTIFF, ASCII grid)")
      ->check(CLI::ExistingFile);
  app.add_flag("--print-config", print_config, "print the configuration in force and exit");
  std::string tls_dir, tls_ca, tls_cert, tls_key, tokens, insecure_role;
  bool insecure = false;
  app.add_option("--tls-dir", tls_dir,
                 "serve mTLS with DIR/ca.pem, DIR/rover.pem, DIR/rover.key (ground_app certs "
                 "init DIR writes them)");
  app.add_option("--tls-ca", tls_ca, "the team CA (PEM) that signs client certificates");
  app.add_option("--tls-cert", tls_cert, "the rover's certificate (PEM)");
  app.add_option("--tls-key", tls_key, "the rover's private key (PEM)");
  app.add_option("--tokens", tokens,
                 "bearer tokens file (YAML: tokens: [{name, role, sha256}]) for tools "
                 "without certificates");
  app.add_flag("--insecure", insecure,
               "serve without TLS on a non-loopback address (every caller is trusted as "
               "--insecure-role)");
  app.add_option("--insecure-role", insecure_role,
                 "role of callers without credentials when serving without TLS "
                 "(observer, operator or supervisor; default operator)");
  std::string robot_file;
  app.add_option("--robot", robot_file,
                 "robot file (docs/robots/*.yaml): the simulated sensors' models and the "
                 "estimator's noise, mounting and gates (default: the simulated rover's)")
      ->check(CLI::ExistingFile);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  RoverServerConfig config;
  if (!config_file.empty()) {
    if (auto s = terramesh::rover::LoadConfigFile(config_file, config); !s.ok()) {
      return Fail(2, s.error().message);
    }
  }
  if (!listen.empty()) config.listen = listen;
  if (!tls_dir.empty()) config.security.tls_dir = tls_dir;
  if (!tls_ca.empty()) config.security.tls_ca_file = tls_ca;
  if (!tls_cert.empty()) config.security.tls_cert_file = tls_cert;
  if (!tls_key.empty()) config.security.tls_key_file = tls_key;
  if (!tokens.empty()) config.security.tokens_file = tokens;
  if (insecure) config.security.insecure = true;
  if (!insecure_role.empty()) {
    auto role = terramesh::api::ParseRole(insecure_role);
    if (!role.ok()) return Fail(2, "--insecure-role: " + role.error().message);
    config.security.insecure_role = *role;
  }
  if (*seed_opt) config.world_seed = seed;
  if (*time_scale_opt) config.time_scale = time_scale;
  if (!clock.empty()) config.clock = clock;
  if (*time_scale_opt && config.clock == "lockstep") {
    return Fail(2,
                "--time-scale paces the wall clock: give --clock wall with it (lockstep runs "
                "as fast as the machine allows)");
  }
  if (!scans_dir.empty()) config.scans_dir = scans_dir;
  if (!replay_archive.empty()) config.replay_archive = replay_archive;
  if (*replay_mission_opt) config.replay_mission = replay_mission;
  if (!config.replay_archive.empty() && !config.scans_dir.empty()) {
    return Fail(2, "--replay " + config.replay_archive + " and --scans " + config.scans_dir +
                       " both replace the LIDAR: give one");
  }
  if (!world_file.empty()) config.world_file = world_file;
  if (!robot_file.empty()) config.robot_file = robot_file;
  if (!start_pose.empty()) {
    if (auto s = terramesh::rover::ParseStartPose(start_pose, config); !s.ok()) {
      return Fail(2, s.error().message);
    }
  }
  if (auto s = config.Validate(); !s.ok()) {
    return Fail(2, (config_file.empty() ? "" : "config " + config_file + ": ") + s.error().message);
  }
  if (print_config) {
    std::cout << terramesh::rover::ToYaml(config);
    return 0;
  }

  spdlog::info("generating world (seed {}, {} m at {} m)", config.world_seed, config.world_size_m,
               config.world_cell_m);
  auto sim = terramesh::rover::BuildSimulatedRover(config);
  if (!sim.ok()) return Fail(2, sim.error().message);
  auto server = terramesh::rover::StartServer(config.listen, *(*sim)->rover, config.security);
  if (!server.ok()) return Fail(2, server.error().message);

  std::cout << "rover_server listening on " << server->address << std::endl;
  if (config.security.tls()) {
    spdlog::info("mTLS: certificate {}, client certificates checked against {}{}",
                 config.security.cert_file(), config.security.ca_file(),
                 config.security.tokens_file.empty()
                     ? ""
                     : "; bearer tokens from " + config.security.tokens_file);
  } else {
    spdlog::warn(
        "INSECURE: no TLS on {}: every caller without a token is '{}' ({}); give --tls-dir for "
        "authenticated callers (docs/api.md, \"Trust model\")",
        server->address, config.security.insecure_name,
        terramesh::api::RoleName(config.security.insecure_role));
  }
  spdlog::info(
      "serving terramesh.v1 Rover, Mapping, Localization, Planning, Guidance, health "
      "and reflection on {} ({})",
      server->address,
      config.clock == "lockstep"
          ? std::string("lockstep clock: rover time runs only for what is asked of it")
          : "wall clock, time scale " + std::to_string(config.time_scale));

  std::thread waiter([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    spdlog::info("signal {}: shutting down", signal);
    server->server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  });
  server->server->Wait();
  waiter.join();
  spdlog::info("stopped");
  return 0;
}
