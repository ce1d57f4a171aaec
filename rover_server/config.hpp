// The rover server's configuration: an aggregate with defaults and units in the names, read from
// YAML (--config FILE), overridden by flags, validated once (docs/api.md, "rover_server").
#pragma once

#include <cstdint>
#include <string>

#include "common/core/error.hpp"
#include "common/localization/fix_gate.hpp"
#include "common/localization/health_policy.hpp"
#include "rover_server/service/auth_config.hpp"

namespace terramesh::rover {

struct RoverServerConfig {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 picks a free one
  bool sim = true;                         // the built-in simulated world (the only back-end now)

  // The simulated world (common/sim WorldConfig; the rest of its fields keep their defaults).
  uint64_t world_seed = 1;
  double world_size_m = 120.0;
  double world_cell_m = 0.25;

  // Where the rover starts, in the map frame; it is put on the ground (RoverPoseOnGround).
  double start_x_m = 20.0;
  double start_y_m = 20.0;
  double start_yaw_deg = 0.0;  // counter-clockwise from map x (east)

  // The LIDAR (common/sim LidarConfig).
  double lidar_azimuth_fov_deg = 40.0;
  double lidar_elevation_fov_deg = 40.0;
  double lidar_azimuth_step_deg = 0.26;
  double lidar_elevation_step_deg = 0.26;
  double lidar_max_range_m = 1500.0;
  double lidar_range_noise_sigma_m = 0.005;

  // A DEM raster (GeoTIFF, ASCII grid: common/io ReadDem) to drive on instead of the generated
  // world (--world FILE); empty: the generated world.
  std::string world_file;
  // Recorded scans to replay instead of the simulated LIDAR (--scans DIR); empty: simulated.
  std::string scans_dir;
  // An archived mission to replay instead of the simulated LIDAR (--replay ARCHIVE,
  // --replay-mission N; docs/api.md, "--replay"): its scans, in order, with their archived poses;
  // the rover starts where its first scan was taken. Empty: no replay. Mission 0: the archive's
  // only mission.
  std::string replay_archive;
  int64_t replay_mission = 0;

  // Rover time (docs/api.md, "Time"): "lockstep" (the simulator's default: rover time advances
  // only by the steps an activity owes, as fast as the machine allows, the same in every run) or
  // "wall" (paced at time_scale rover seconds per wall second; real devices need it).
  std::string clock = "lockstep";
  double time_scale = 1.0;
  double control_rate_hz = 100.0;
  // Safety timeouts, wall seconds: every client silent this long while driving stops the rover;
  // the lease is lost this long after its last keep-alive.
  double link_timeout_s = 5.0;
  double lease_timeout_s = 10.0;
  // ExecuteSegment refuses a segment whose start is farther than this from the rover.
  double start_tolerance_m = 1.0;

  // The a-priori terrain: a DEM of the world at this cell size with Gaussian height noise.
  double prior_cell_m = 0.5;
  double prior_noise_sigma_m = 0.02;

  // Localisation (docs/api.md, "Localisation"): what a scan registers against — "prior" (the
  // a-priori DEM), "composite" (scan meshes over it) or "scans" (the scan meshes alone) — and
  // the ICP variant: "plane" (point-to-plane), "icp7" (the paper's 7-D), "point".
  std::string localization_target = "prior";
  std::string localization_method = "plane";
  // The fix gate's thresholds (YAML section fix_gate, keys = the field names) and the health policy
  // that blocks approvals (section health_policy) (docs/localization.md).
  localization::FixGateConfig fix_gate;
  localization::HealthPolicyConfig health_policy;

  // A robot file (docs/robots/*.yaml, --robot FILE): the simulated IMU, wheels, slip and compass
  // and the estimator's noise, mounting and gates come from it instead of imu.preset and the
  // defaults. Empty: unchanged (the IMU300 preset, the default models and estimator).
  std::string robot_file;

  // Motion sensors: simulated unless a serial device is named.
  std::string imu_preset = "imu300";  // ideal, imu300, isis, dmars (common/sim ImuPreset)
  std::string imu_device;             // binary IMU packets on this serial port
  uint32_t imu_baud = 115200;
  double imu_timeout_s = 0.2;  // silence before TIMEOUT (rover s in simulation, wall s on serial)
  std::string compass_device;  // NMEA-0183 HDT/HDG on this serial port
  uint32_t compass_baud = 4800;
  double compass_timeout_s = 1.0;
  double wheels_timeout_s = 0.3;

  // Simulated faults (tests): a sensor falls silent once the rover has driven this far, metres;
  // 0: never.
  double fault_imu_silent_after_m = 0.0;
  double fault_wheels_silent_after_m = 0.0;
  double fault_compass_silent_after_m = 0.0;

  // Lockstep: the rover time each activity takes (RoverConfig::lockstep_*).
  double lockstep_warmup_s = 1.0;
  double lockstep_mesh_s = 1.0;
  double lockstep_localize_s = 3.0;
  double lockstep_plan_s = 1.0;

  // Who may call (docs/api.md, "Trust model"): TLS files, tokens, the insecure principal.
  AuthConfig security;

  // What a call may cost (docs/api.md, "Bounds").
  double store_max_mb = 1024.0;         // kept scans and meshes; the oldest are evicted beyond
  uint32_t max_telemetry_streams = 64;  // concurrent StreamTelemetry calls
  uint32_t max_plan_segments = 500;     // segments of one plan
  uint32_t audit_records_kept = 10000;  // the newest audit records

  // Names the first bad field ("start_pose.x_m: 200 is outside the 120 m world").
  Status Validate() const;
};

// Reads a YAML file into `config` (keys absent from the file keep their values). Unknown keys,
// wrong types and unreadable files are errors naming the file and the key.
Status LoadConfigFile(const std::string& path, RoverServerConfig& config);
// Parses the YAML text (for tests); `name` is used in error messages.
Status LoadConfigText(const std::string& text, const std::string& name, RoverServerConfig& config);
// The configuration as YAML, in the layout LoadConfigFile reads (--print-config).
std::string ToYaml(const RoverServerConfig& config);

// "x,y,yaw" (m, m, deg) as given to --start-pose.
Status ParseStartPose(const std::string& text, RoverServerConfig& config);

}  // namespace terramesh::rover
