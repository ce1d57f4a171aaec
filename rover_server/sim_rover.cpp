#include "rover_server/sim_rover.hpp"

#include "common/estimation/robot_config.hpp"
#include "common/guidance/robot_sim.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "common/io/dem_io.hpp"
#include "common/sim/ground_world.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "rover_server/drivers/archive_scans.hpp"
#include "rover_server/drivers/serial_sensors.hpp"
#include "rover_server/drivers/sim_body.hpp"

namespace terramesh::rover {

SimulatedRover::~SimulatedRover() {
  rover.reset();  // the control loop, drivers and LIDAR before the ground and world they use
  ground.reset();
}

sim::WorldConfig WorldConfigOf(const RoverServerConfig& config) {
  sim::WorldConfig w;
  w.seed = config.world_seed;
  w.size_m = config.world_size_m;
  w.cell_m = config.world_cell_m;
  return w;
}

sim::LidarConfig LidarConfigOf(const RoverServerConfig& config) {
  sim::LidarConfig l;
  l.azimuth_fov_rad = DegToRad(config.lidar_azimuth_fov_deg);
  l.elevation_fov_rad = DegToRad(config.lidar_elevation_fov_deg);
  l.azimuth_step_rad = DegToRad(config.lidar_azimuth_step_deg);
  l.elevation_step_rad = DegToRad(config.lidar_elevation_step_deg);
  l.max_range_m = config.lidar_max_range_m;
  l.range_noise_sigma_m = config.lidar_range_noise_sigma_m;
  return l;
}

RoverConfig RoverConfigOf(const RoverServerConfig& config) {
  RoverConfig r;
  r.control.control_rate_hz = config.control_rate_hz;
  r.control.time_scale = config.time_scale;
  r.control.lockstep = config.clock == "lockstep";
  r.lockstep_warmup_s = config.lockstep_warmup_s;
  r.lockstep_mesh_s = config.lockstep_mesh_s;
  r.lockstep_localize_s = config.lockstep_localize_s;
  r.lockstep_plan_s = config.lockstep_plan_s;
  r.control.link_timeout_s = config.link_timeout_s;
  r.lease.timeout_s = config.lease_timeout_s;
  r.start_tolerance_m = config.start_tolerance_m;
  r.store_max_bytes = static_cast<size_t>(config.store_max_mb * 1024.0 * 1024.0);
  r.max_telemetry_streams = config.max_telemetry_streams;
  r.max_plan_segments = config.max_plan_segments;
  r.audit_records_kept = config.audit_records_kept;
  r.localize_against =
      config.localization_target == "composite" ? RoverConfig::LocalizeTarget::kComposite
      : config.localization_target == "scans"   ? RoverConfig::LocalizeTarget::kScans
                                                : RoverConfig::LocalizeTarget::kPrior;
  r.fix_gate = config.fix_gate;
  // The ICP remaps its steps with the gate's degeneracy threshold (docs/localization.md).
  r.localization.icp.remap_min_eigenvalue = config.fix_gate.min_constraint_eigenvalue;
  r.health_policy = config.health_policy;
  auto method = registration::ParseIcpMethod(config.localization_method);
  if (method.ok()) r.localization.icp.method = *method;
  return r;
}

terrain::DemRaster PriorDemOf(const sim::World& world, double cell_m, double noise_sigma_m,
                              uint64_t seed) {
  const double width = world.ground.width_m(), height = world.ground.height_m();
  terrain::DemRaster dem;
  dem.cols = static_cast<int32_t>(std::floor(width / cell_m));
  dem.rows = static_cast<int32_t>(std::floor(height / cell_m));
  dem.cell_x_m = dem.cell_y_m = cell_m;
  dem.origin_x_m = 0.0;
  dem.origin_y_m = dem.rows * cell_m;
  dem.heights_m.resize(static_cast<size_t>(dem.rows) * static_cast<size_t>(dem.cols));
  std::mt19937_64 rng(seed ^ 0x5EEDDE11ull);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int32_t r = 0; r < dem.rows; ++r) {
    for (int32_t c = 0; c < dem.cols; ++c) {
      const Eigen::Vector2d p = dem.CellCentre(r, c);
      auto z = world.GroundHeight(p.x(), p.y());
      dem.heights_m[static_cast<size_t>(r) * static_cast<size_t>(dem.cols) +
                    static_cast<size_t>(c)] = (z.ok() ? *z : 0.0) + noise_sigma_m * noise(rng);
    }
  }
  return dem;
}

namespace {

Result<sim::World> LoadWorld(const RoverServerConfig& config) {
  if (config.world_file.empty()) {
    const sim::WorldConfig world_config = WorldConfigOf(config);
    if (Status s = world_config.Validate(); !s.ok()) {
      return InvalidArgument("world: " + s.error().message);
    }
    auto world = sim::GenerateWorld(world_config);
    if (!world.ok()) return Error{world.error().code, "world: " + world.error().message};
    return world;
  }
  auto dem = io::ReadDem(config.world_file);
  if (!dem.ok()) return Error{dem.error().code, "--world: " + dem.error().message};
  if (dem->valid_count() != static_cast<int64_t>(dem->heights_m.size())) {
    return InvalidArgument(
        "--world " + config.world_file + ": " +
        std::to_string(static_cast<int64_t>(dem->heights_m.size()) - dem->valid_count()) +
        " cells without data (a world must be complete)");
  }
  if (std::abs(dem->cell_size_x_m - dem->cell_size_y_m) > 1e-9 * dem->cell_size_x_m) {
    return InvalidArgument("--world " + config.world_file + ": cells are not square");
  }
  std::vector<float> heights(dem->heights_m.begin(), dem->heights_m.end());
  auto world = sim::WorldFromHeightmap(heights, dem->rows, dem->cols, dem->cell_size_x_m);
  if (!world.ok()) return Error{world.error().code, "--world: " + world.error().message};
  return world;
}

}  // namespace

Result<std::unique_ptr<SimulatedRover>> BuildSimulatedRover(const RoverServerConfig& config) {
  TM_RETURN_IF_ERROR(config.Validate());
  auto world = LoadWorld(config);
  if (!world.ok()) return world.error();
  auto out = std::make_unique<SimulatedRover>();
  out->world = std::make_unique<sim::World>(std::move(world).value());
  const sim::World& w = *out->world;
  if (!w.ground.Contains(config.start_x_m, config.start_y_m)) {
    return InvalidArgument("start_pose: (" + std::to_string(config.start_x_m) + ", " +
                           std::to_string(config.start_y_m) + ") is off the world");
  }
  out->ground = std::make_unique<sim::WorldGround>(w);

  // A replayed mission: the rover starts where its first scan was taken,
  // T_map_base = T_map_scanner * T_base_scanner^-1, placed on the ground at that x, y and heading.
  const sim::LidarConfig lidar_config = LidarConfigOf(config);
  std::unique_ptr<ArchiveScans> replay;
  double start_x_m = config.start_x_m, start_y_m = config.start_y_m;
  double start_yaw_rad = DegToRad(config.start_yaw_deg);
  if (!config.replay_archive.empty()) {
    auto scans = ArchiveScans::Open(config.replay_archive, config.replay_mission);
    if (!scans.ok()) return scans.error();
    replay = std::move(scans).value();
    const Pose3 T_map_base = replay->T_map_scanner_first() * lidar_config.T_base_scanner.inverse();
    start_x_m = T_map_base.translation().x();
    start_y_m = T_map_base.translation().y();
    const Eigen::Matrix3d R = T_map_base.rotation();
    start_yaw_rad = std::atan2(R(1, 0), R(0, 0));
    if (!w.ground.Contains(start_x_m, start_y_m)) {
      return InvalidArgument("--replay " + config.replay_archive + ": mission " +
                             std::to_string(replay->mission_id()) + "'s first scan stands at (" +
                             std::to_string(start_x_m) + ", " + std::to_string(start_y_m) +
                             "), off this world: give the world it was recorded on (--seed, "
                             "--world)");
    }
  }

  RoverParts parts;
  parts.world_seed = config.world_seed;
  parts.config = RoverConfigOf(config);
  if (Status s = parts.config.control.Validate(); !s.ok()) return s.error();

  SimBodyConfig body_config;
  auto preset = sim::ParseImuPreset(config.imu_preset);
  if (!preset.ok()) return Error{preset.error().code, "imu.preset: " + preset.error().message};
  body_config.imu = sim::MakeImuPreset(*preset);
  if (!config.robot_file.empty()) {
    auto robot = estimation::LoadRobotFile(config.robot_file);
    if (!robot.ok()) return Error{robot.error().code, "--robot: " + robot.error().message};
    if (robot->imu.mounting.from_tf) {
      return InvalidArgument("--robot " + config.robot_file +
                             ": imu.mounting.from_tf reads a bag's static tf; the simulated rover "
                             "needs the mounting in the file");
    }
    body_config.imu = guidance::SimImuFor(*robot);
    body_config.wheels = guidance::SimWheelsFor(*robot);
    body_config.compass = guidance::SimCompassFor(*robot);
    body_config.rover.slip = guidance::SimSlipFor(*robot);
    body_config.q_base_imu = robot->imu.mounting.q_base_sensor;
    body_config.t_base_imu_m = robot->imu.mounting.t_base_sensor_m;
    parts.config.control.odometry = estimation::OdometryConfigFor(*robot);
    parts.config.control.imu_mounting = robot->imu.mounting;
    if (Status s = parts.config.control.Validate(); !s.ok()) {
      return Error{s.error().code, "--robot: " + s.error().message};
    }
  }
  body_config.imu.rate_hz = config.control_rate_hz;
  const auto never = [](double m) { return m > 0.0 ? m : std::numeric_limits<double>::infinity(); };
  body_config.faults.imu_silent_after_m = never(config.fault_imu_silent_after_m);
  body_config.faults.wheels_silent_after_m = never(config.fault_wheels_silent_after_m);
  body_config.faults.compass_silent_after_m = never(config.fault_compass_silent_after_m);
  auto body = SimBody::Create(*out->ground, body_config, start_x_m, start_y_m, start_yaw_rad,
                              config.world_seed);
  if (!body.ok()) return Error{body.error().code, "start_pose: " + body.error().message};
  SimBody& b = **body;
  parts.T_map_base_start = b.T_map_base();
  parts.world = std::move(body).value();

  if (config.imu_device.empty()) {
    parts.imu = std::make_unique<SimImuDriver>(b, config.imu_timeout_s);
  } else {
    auto imu = SerialImuDriver::Open({config.imu_device, config.imu_baud, config.imu_timeout_s});
    if (!imu.ok()) return Error{imu.error().code, "imu.device: " + imu.error().message};
    parts.imu = std::move(imu).value();
  }
  if (config.compass_device.empty()) {
    parts.compass = std::make_unique<SimCompassDriver>(b, config.compass_timeout_s);
  } else {
    auto compass = SerialCompassDriver::Open(
        {config.compass_device, config.compass_baud, config.compass_timeout_s});
    if (!compass.ok()) {
      return Error{compass.error().code, "compass.device: " + compass.error().message};
    }
    parts.compass = std::move(compass).value();
  }
  parts.wheels = std::make_unique<SimWheelDriver>(b, config.wheels_timeout_s);
  parts.drive = std::make_unique<SimDrive>(b);

  if (replay) {
    parts.lidar =
        std::make_unique<ReplayLidarDriver>(std::move(replay), lidar_config.T_base_scanner);
  } else if (config.scans_dir.empty()) {
    auto lidar = sim::LidarSimulator::Create(w, lidar_config);
    if (!lidar.ok()) return Error{lidar.error().code, "lidar: " + lidar.error().message};
    parts.lidar = std::make_unique<SimLidarDriver>(
        std::make_unique<sim::LidarSimulator>(std::move(lidar).value()));
  } else {
    auto folder = ReplayLidarDriver::Open(config.scans_dir, lidar_config.T_base_scanner);
    if (!folder.ok()) return folder.error();
    parts.lidar = std::move(folder).value();
  }

  auto map = RoverMap::Create(
      PriorDemOf(w, config.prior_cell_m, config.prior_noise_sigma_m, config.world_seed));
  if (!map.ok()) return Error{map.error().code, "prior: " + map.error().message};
  parts.map = std::move(map).value();
  out->rover = std::make_unique<Rover>(std::move(parts));
  return out;
}

}  // namespace terramesh::rover
