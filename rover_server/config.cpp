#include "rover_server/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace terramesh::rover {
namespace {

// Reads key `key` of `node` into `out` with the type of `out`; `where` is "file: section.key".
template <class T>
Status Read(const YAML::Node& node, const std::string& key, const std::string& where, T& out) {
  const YAML::Node v = node[key];
  if (!v) return Status::Ok();
  try {
    out = v.as<T>();
  } catch (const YAML::Exception&) {
    std::string got = v.IsScalar() ? "'" + v.Scalar() + "'" : "a non-scalar value";
    const char* expected = std::is_same_v<T, bool>          ? "true or false"
                           : std::is_same_v<T, std::string> ? "a string"
                           : std::is_integral_v<T>          ? "a non-negative integer"
                                                            : "a number";
    return InvalidArgument(where + key + ": expected " + expected + ", got " + got);
  }
  return Status::Ok();
}

Status CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed,
                 const std::string& where) {
  if (!node.IsMap()) return InvalidArgument(where + ": expected a mapping");
  std::set<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!seen.insert(key).second) {
      return InvalidArgument(where + key + ": given twice (line " +
                             std::to_string(kv.first.Mark().line + 1) + ")");
    }
    if (allowed.count(key) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      return InvalidArgument(where + key + ": unknown key (expected one of: " + list + ")");
    }
  }
  return Status::Ok();
}

}  // namespace

Status RoverServerConfig::Validate() const {
  TM_RETURN_IF_ERROR(CheckListen(listen));
  // Every number is range-checked: the bounds keep what the rover allocates and computes finite
  // (a 1e-6 m DEM cell or a 1e-9 Hz control loop would never finish).
  struct Range {
    const char* name;
    double value, min, max;
  };
  const Range ranges[] = {
      {"world.size_m", world_size_m, 10.0, 2000.0},
      {"world.cell_m", world_cell_m, 0.05, 10.0},
      {"start_pose.yaw_deg", start_yaw_deg, -360.0, 360.0},
      {"lidar.azimuth_fov_deg", lidar_azimuth_fov_deg, 1.0, 360.0},
      {"lidar.elevation_fov_deg", lidar_elevation_fov_deg, 1.0, 180.0},
      {"lidar.azimuth_step_deg", lidar_azimuth_step_deg, 0.01, 10.0},
      {"lidar.elevation_step_deg", lidar_elevation_step_deg, 0.01, 10.0},
      {"lidar.max_range_m", lidar_max_range_m, 1.0, 5000.0},
      {"lidar.range_noise_sigma_m", lidar_range_noise_sigma_m, 0.0, 1.0},
      {"time.scale", time_scale, 0.01, 1000.0},
      {"time.control_rate_hz", control_rate_hz, 1.0, 1000.0},
      {"link.timeout_s", link_timeout_s, 0.1, 600.0},
      {"lease.timeout_s", lease_timeout_s, 0.5, 3600.0},
      {"approval.start_tolerance_m", start_tolerance_m, 0.01, 10.0},
      {"prior.cell_m", prior_cell_m, 0.05, 10.0},
      {"prior.noise_sigma_m", prior_noise_sigma_m, 0.0, 1.0},
      {"imu.timeout_s", imu_timeout_s, 0.001, 60.0},
      {"compass.timeout_s", compass_timeout_s, 0.001, 60.0},
      {"wheels.timeout_s", wheels_timeout_s, 0.001, 60.0},
      {"sim_faults.imu_silent_after_m", fault_imu_silent_after_m, 0.0, 1e6},
      {"sim_faults.wheels_silent_after_m", fault_wheels_silent_after_m, 0.0, 1e6},
      {"sim_faults.compass_silent_after_m", fault_compass_silent_after_m, 0.0, 1e6},
      {"limits.store_max_mb", store_max_mb, 16.0, 65536.0},
      {"lockstep.warmup_s", lockstep_warmup_s, 0.0, 60.0},
      {"lockstep.mesh_s", lockstep_mesh_s, 0.0, 600.0},
      {"lockstep.localize_s", lockstep_localize_s, 0.0, 600.0},
      {"lockstep.plan_s", lockstep_plan_s, 0.0, 600.0},
      {"limits.max_telemetry_streams", static_cast<double>(max_telemetry_streams), 1.0, 200.0},
      {"limits.max_plan_segments", static_cast<double>(max_plan_segments), 1.0, 10000.0},
      {"limits.audit_records_kept", static_cast<double>(audit_records_kept), 100.0, 1e6},
      {"imu.baud", static_cast<double>(imu_baud), 300.0, 4e6},
      {"compass.baud", static_cast<double>(compass_baud), 300.0, 4e6},
  };
  for (const Range& r : ranges) {
    if (!std::isfinite(r.value) || r.value < r.min || r.value > r.max) {
      std::ostringstream msg;
      msg << r.name << ": " << r.value << " (expected " << r.min << " to " << r.max << ")";
      return InvalidArgument(msg.str());
    }
  }
  // What the bounds above still allow in combination.
  constexpr double kMaxGridCells = 4096.0 * 4096.0;
  for (const auto& [name, cell] : {std::pair<const char*, double>{"world.cell_m", world_cell_m},
                                   {"prior.cell_m", prior_cell_m}}) {
    if (cell > world_size_m / 4) {
      return InvalidArgument(std::string(name) + ": " + std::to_string(cell) +
                             " is too coarse for the " + std::to_string(world_size_m) + " m world");
    }
    if (const double cells = std::pow(world_size_m / cell, 2); cells > kMaxGridCells) {
      return InvalidArgument(std::string(name) + ": " + std::to_string(cell) + " m makes " +
                             std::to_string(static_cast<int64_t>(cells)) + " cells over the " +
                             std::to_string(world_size_m) + " m world (at most 4096 x 4096)");
    }
  }
  constexpr double kMaxBeams = 4e6;
  if (const double beams = (lidar_azimuth_fov_deg / lidar_azimuth_step_deg) *
                           (lidar_elevation_fov_deg / lidar_elevation_step_deg);
      beams > kMaxBeams) {
    return InvalidArgument("lidar: a " + std::to_string(lidar_azimuth_fov_deg) + " x " +
                           std::to_string(lidar_elevation_fov_deg) + " deg field at " +
                           std::to_string(lidar_azimuth_step_deg) + " x " +
                           std::to_string(lidar_elevation_step_deg) + " deg steps is " +
                           std::to_string(static_cast<int64_t>(beams)) +
                           " beams per scan (at most 4,000,000)");
  }
  if (!std::isfinite(start_x_m) || start_x_m < 0.0 || start_x_m > world_size_m) {
    return InvalidArgument("start_pose.x_m: " + std::to_string(start_x_m) + " is outside the " +
                           std::to_string(world_size_m) + " m world");
  }
  if (!std::isfinite(start_y_m) || start_y_m < 0.0 || start_y_m > world_size_m) {
    return InvalidArgument("start_pose.y_m: " + std::to_string(start_y_m) + " is outside the " +
                           std::to_string(world_size_m) + " m world");
  }
  if (localization_target != "prior" && localization_target != "composite" &&
      localization_target != "scans") {
    return InvalidArgument("localization.target: '" + localization_target +
                           "' (expected prior, composite or scans)");
  }
  if (localization_method != "plane" && localization_method != "icp7" &&
      localization_method != "point") {
    return InvalidArgument("localization.method: '" + localization_method +
                           "' (expected plane, icp7 or point)");
  }
  if (clock != "lockstep" && clock != "wall") {
    return InvalidArgument("time.clock: '" + clock + "' (expected lockstep or wall)");
  }
  if (clock == "lockstep" && time_scale != 1.0) {
    return InvalidArgument("time.scale: " + std::to_string(time_scale) +
                           " paces the wall clock: set time.clock: wall with it (lockstep runs "
                           "as fast as the machine allows)");
  }
  if (clock == "lockstep") {
    for (const auto& [field, device] :
         {std::pair<const char*, std::string>{"imu.device", imu_device},
          {"compass.device", compass_device}}) {
      if (!device.empty()) {
        return InvalidArgument(std::string(field) + ": '" + device +
                               "' is a real device: it keeps wall time, so run with "
                               "--clock wall (time.clock: wall)");
      }
    }
  }
  if (Status s = fix_gate.Validate(); !s.ok()) {
    return InvalidArgument("fix_gate." + s.error().message.substr(s.error().message.find('.') + 1));
  }
  if (Status s = health_policy.Validate(); !s.ok()) {
    return InvalidArgument("health_policy." +
                           s.error().message.substr(s.error().message.find('.') + 1));
  }
  if (!replay_archive.empty() && !scans_dir.empty()) {
    return InvalidArgument("replay.archive: '" + replay_archive + "' and scans_dir: '" + scans_dir +
                           "' both replace the LIDAR (--replay, --scans): give one");
  }
  if (replay_mission < 0) {
    return InvalidArgument("replay.mission: " + std::to_string(replay_mission) +
                           " (a mission id is positive; 0: the archive's only mission)");
  }
  if (replay_mission != 0 && replay_archive.empty()) {
    return InvalidArgument("replay.mission: " + std::to_string(replay_mission) +
                           " without replay.archive (--replay ARCHIVE)");
  }
  if (!sim) {
    return InvalidArgument(
        "sim: false is not available: the drive and the wheel encoders exist only in "
        "simulation (serial devices: imu.device, compass.device)");
  }
  if (Status s = security.Validate(listen); !s.ok()) {
    return InvalidArgument("security." + s.error().message);
  }
  return Status::Ok();
}

Status LoadConfigText(const std::string& text, const std::string& name, RoverServerConfig& config) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(name + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root.IsNull()) return Status::Ok();  // an empty file: every default
  const std::string at = name + ": ";
  TM_RETURN_IF_ERROR(CheckKeys(
      root, {"listen",  "sim",      "world",      "start_pose",    "lidar",    "scans_dir",
             "time",    "link",     "lease",      "approval",      "prior",    "imu",
             "compass", "wheels",   "sim_faults", "localization",  "security", "limits",
             "robot",   "lockstep", "fix_gate",   "health_policy", "replay"},
      at));
  TM_RETURN_IF_ERROR(Read(root, "robot", at, config.robot_file));
  TM_RETURN_IF_ERROR(Read(root, "listen", at, config.listen));
  TM_RETURN_IF_ERROR(Read(root, "sim", at, config.sim));
  TM_RETURN_IF_ERROR(Read(root, "scans_dir", at, config.scans_dir));
  // Sections of plain keys: (section, {key -> field}).
  struct Field {
    const char* key;
    double* d = nullptr;
    std::string* s = nullptr;
    uint32_t* u = nullptr;
    bool* b = nullptr;
    int32_t* i = nullptr;
  };
  std::string insecure_role(api::RoleName(config.security.insecure_role));
  localization::FixGateConfig& g = config.fix_gate;
  localization::HealthPolicyConfig& h = config.health_policy;
  const std::vector<std::pair<const char*, std::vector<Field>>> sections = {
      {"time",
       {{"scale", &config.time_scale},
        {"control_rate_hz", &config.control_rate_hz},
        {"clock", nullptr, &config.clock}}},
      {"lockstep",
       {{"warmup_s", &config.lockstep_warmup_s},
        {"mesh_s", &config.lockstep_mesh_s},
        {"localize_s", &config.lockstep_localize_s},
        {"plan_s", &config.lockstep_plan_s}}},
      {"link", {{"timeout_s", &config.link_timeout_s}}},
      {"lease", {{"timeout_s", &config.lease_timeout_s}}},
      {"approval", {{"start_tolerance_m", &config.start_tolerance_m}}},
      {"prior", {{"cell_m", &config.prior_cell_m}, {"noise_sigma_m", &config.prior_noise_sigma_m}}},
      {"imu",
       {{"preset", nullptr, &config.imu_preset},
        {"device", nullptr, &config.imu_device},
        {"baud", nullptr, nullptr, &config.imu_baud},
        {"timeout_s", &config.imu_timeout_s}}},
      {"compass",
       {{"device", nullptr, &config.compass_device},
        {"baud", nullptr, nullptr, &config.compass_baud},
        {"timeout_s", &config.compass_timeout_s}}},
      {"wheels", {{"timeout_s", &config.wheels_timeout_s}}},
      {"localization",
       {{"target", nullptr, &config.localization_target},
        {"method", nullptr, &config.localization_method}}},
      {"fix_gate",
       {{"convergence_window", nullptr, nullptr, nullptr, nullptr, &g.convergence_window},
        {"converged_translation_m", &g.converged_translation_m},
        {"converged_rotation_rad", &g.converged_rotation_rad},
        {"converged_cost_change", &g.converged_cost_change},
        {"max_rms_m", &g.max_rms_m},
        {"min_inlier_ratio", &g.min_inlier_ratio},
        {"min_constraint_eigenvalue", &g.min_constraint_eigenvalue},
        {"min_constrained_directions", nullptr, nullptr, nullptr, nullptr,
         &g.min_constrained_directions},
        {"max_correction_m", &g.max_correction_m},
        {"max_correction_yaw_rad", &g.max_correction_yaw_rad},
        {"gate_position_m", &g.gate_position_m},
        {"gate_position_per_m", &g.gate_position_per_m},
        {"gate_yaw_rad", &g.gate_yaw_rad},
        {"fix_position_sigma_m", &g.fix_position_sigma_m},
        {"fix_rotation_sigma_rad", &g.fix_rotation_sigma_rad}}},
      {"health_policy",
       {{"max_distance_since_fix_m", &h.max_distance_since_fix_m},
        {"max_position_sigma_m", &h.max_position_sigma_m},
        {"max_yaw_sigma_rad", &h.max_yaw_sigma_rad}}},
      {"limits",
       {{"store_max_mb", &config.store_max_mb},
        {"max_telemetry_streams", nullptr, nullptr, &config.max_telemetry_streams},
        {"max_plan_segments", nullptr, nullptr, &config.max_plan_segments},
        {"audit_records_kept", nullptr, nullptr, &config.audit_records_kept}}},
      {"security",
       {{"tls_dir", nullptr, &config.security.tls_dir},
        {"ca_file", nullptr, &config.security.tls_ca_file},
        {"cert_file", nullptr, &config.security.tls_cert_file},
        {"key_file", nullptr, &config.security.tls_key_file},
        {"tokens_file", nullptr, &config.security.tokens_file},
        {"insecure_name", nullptr, &config.security.insecure_name},
        {"insecure_role", nullptr, &insecure_role},
        {"insecure", nullptr, nullptr, nullptr, &config.security.insecure},
        {"reload_interval_s", &config.security.reload_interval_s}}},
      {"sim_faults",
       {{"imu_silent_after_m", &config.fault_imu_silent_after_m},
        {"wheels_silent_after_m", &config.fault_wheels_silent_after_m},
        {"compass_silent_after_m", &config.fault_compass_silent_after_m}}}};
  for (const auto& [section, fields] : sections) {
    const YAML::Node node = root[section];
    if (!node) continue;
    const std::string sat = at + section + ".";
    std::set<std::string> keys;
    for (const Field& f : fields) keys.insert(f.key);
    TM_RETURN_IF_ERROR(CheckKeys(node, keys, sat));
    for (const Field& f : fields) {
      if (f.d) TM_RETURN_IF_ERROR(Read(node, f.key, sat, *f.d));
      if (f.s) TM_RETURN_IF_ERROR(Read(node, f.key, sat, *f.s));
      if (f.u) TM_RETURN_IF_ERROR(Read(node, f.key, sat, *f.u));
      if (f.b) TM_RETURN_IF_ERROR(Read(node, f.key, sat, *f.b));
      if (f.i) TM_RETURN_IF_ERROR(Read(node, f.key, sat, *f.i));
    }
  }
  auto role = api::ParseRole(insecure_role);
  if (!role.ok()) return InvalidArgument(at + "security.insecure_role: " + role.error().message);
  config.security.insecure_role = *role;
  if (const YAML::Node w = root["world"]) {
    const std::string wat = at + "world.";
    TM_RETURN_IF_ERROR(CheckKeys(w, {"seed", "size_m", "cell_m", "file"}, wat));
    TM_RETURN_IF_ERROR(Read(w, "file", wat, config.world_file));
    TM_RETURN_IF_ERROR(Read(w, "seed", wat, config.world_seed));
    TM_RETURN_IF_ERROR(Read(w, "size_m", wat, config.world_size_m));
    TM_RETURN_IF_ERROR(Read(w, "cell_m", wat, config.world_cell_m));
  }
  if (const YAML::Node r = root["replay"]) {
    const std::string rat = at + "replay.";
    TM_RETURN_IF_ERROR(CheckKeys(r, {"archive", "mission"}, rat));
    TM_RETURN_IF_ERROR(Read(r, "archive", rat, config.replay_archive));
    TM_RETURN_IF_ERROR(Read(r, "mission", rat, config.replay_mission));
  }
  if (const YAML::Node p = root["start_pose"]) {
    const std::string pat = at + "start_pose.";
    TM_RETURN_IF_ERROR(CheckKeys(p, {"x_m", "y_m", "yaw_deg"}, pat));
    TM_RETURN_IF_ERROR(Read(p, "x_m", pat, config.start_x_m));
    TM_RETURN_IF_ERROR(Read(p, "y_m", pat, config.start_y_m));
    TM_RETURN_IF_ERROR(Read(p, "yaw_deg", pat, config.start_yaw_deg));
  }
  if (const YAML::Node l = root["lidar"]) {
    const std::string lat = at + "lidar.";
    TM_RETURN_IF_ERROR(CheckKeys(l,
                                 {"azimuth_fov_deg", "elevation_fov_deg", "azimuth_step_deg",
                                  "elevation_step_deg", "max_range_m", "range_noise_sigma_m"},
                                 lat));
    TM_RETURN_IF_ERROR(Read(l, "azimuth_fov_deg", lat, config.lidar_azimuth_fov_deg));
    TM_RETURN_IF_ERROR(Read(l, "elevation_fov_deg", lat, config.lidar_elevation_fov_deg));
    TM_RETURN_IF_ERROR(Read(l, "azimuth_step_deg", lat, config.lidar_azimuth_step_deg));
    TM_RETURN_IF_ERROR(Read(l, "elevation_step_deg", lat, config.lidar_elevation_step_deg));
    TM_RETURN_IF_ERROR(Read(l, "max_range_m", lat, config.lidar_max_range_m));
    TM_RETURN_IF_ERROR(Read(l, "range_noise_sigma_m", lat, config.lidar_range_noise_sigma_m));
  }
  return Status::Ok();
}

Status LoadConfigFile(const std::string& path, RoverServerConfig& config) {
  std::ifstream in(path);
  if (!in) return NotFound("config " + path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return LoadConfigText(text.str(), "config " + path, config);
}

std::string ToYaml(const RoverServerConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << YAML::BeginMap;
  out << YAML::Key << "listen" << YAML::Value << c.listen;
  out << YAML::Key << "sim" << YAML::Value << c.sim;
  out << YAML::Key << "world" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "seed" << YAML::Value << c.world_seed;
  out << YAML::Key << "size_m" << YAML::Value << c.world_size_m;
  out << YAML::Key << "cell_m" << YAML::Value << c.world_cell_m;
  if (!c.world_file.empty()) out << YAML::Key << "file" << YAML::Value << c.world_file;
  out << YAML::EndMap;
  out << YAML::Key << "start_pose" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "x_m" << YAML::Value << c.start_x_m;
  out << YAML::Key << "y_m" << YAML::Value << c.start_y_m;
  out << YAML::Key << "yaw_deg" << YAML::Value << c.start_yaw_deg;
  out << YAML::EndMap;
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "azimuth_fov_deg" << YAML::Value << c.lidar_azimuth_fov_deg;
  out << YAML::Key << "elevation_fov_deg" << YAML::Value << c.lidar_elevation_fov_deg;
  out << YAML::Key << "azimuth_step_deg" << YAML::Value << c.lidar_azimuth_step_deg;
  out << YAML::Key << "elevation_step_deg" << YAML::Value << c.lidar_elevation_step_deg;
  out << YAML::Key << "max_range_m" << YAML::Value << c.lidar_max_range_m;
  out << YAML::Key << "range_noise_sigma_m" << YAML::Value << c.lidar_range_noise_sigma_m;
  out << YAML::EndMap;
  if (!c.scans_dir.empty()) out << YAML::Key << "scans_dir" << YAML::Value << c.scans_dir;
  if (!c.replay_archive.empty()) {
    out << YAML::Key << "replay" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "archive" << YAML::Value << c.replay_archive;
    out << YAML::Key << "mission" << YAML::Value << c.replay_mission;
    out << YAML::EndMap;
  }
  if (!c.robot_file.empty()) out << YAML::Key << "robot" << YAML::Value << c.robot_file;
  const auto section = [&](const char* name,
                           std::initializer_list<std::pair<const char*, double>> values) {
    out << YAML::Key << name << YAML::Value << YAML::BeginMap;
    for (const auto& [k, v] : values) out << YAML::Key << k << YAML::Value << v;
    out << YAML::EndMap;
  };
  out << YAML::Key << "time" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "clock" << YAML::Value << c.clock;
  out << YAML::Key << "scale" << YAML::Value << c.time_scale;
  out << YAML::Key << "control_rate_hz" << YAML::Value << c.control_rate_hz;
  out << YAML::EndMap;
  section("lockstep", {{"warmup_s", c.lockstep_warmup_s},
                       {"mesh_s", c.lockstep_mesh_s},
                       {"localize_s", c.lockstep_localize_s},
                       {"plan_s", c.lockstep_plan_s}});
  section("link", {{"timeout_s", c.link_timeout_s}});
  section("lease", {{"timeout_s", c.lease_timeout_s}});
  section("approval", {{"start_tolerance_m", c.start_tolerance_m}});
  section("prior", {{"cell_m", c.prior_cell_m}, {"noise_sigma_m", c.prior_noise_sigma_m}});
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "preset" << YAML::Value << c.imu_preset;
  if (!c.imu_device.empty()) out << YAML::Key << "device" << YAML::Value << c.imu_device;
  out << YAML::Key << "baud" << YAML::Value << c.imu_baud;
  out << YAML::Key << "timeout_s" << YAML::Value << c.imu_timeout_s;
  out << YAML::EndMap;
  out << YAML::Key << "compass" << YAML::Value << YAML::BeginMap;
  if (!c.compass_device.empty()) out << YAML::Key << "device" << YAML::Value << c.compass_device;
  out << YAML::Key << "baud" << YAML::Value << c.compass_baud;
  out << YAML::Key << "timeout_s" << YAML::Value << c.compass_timeout_s;
  out << YAML::EndMap;
  section("wheels", {{"timeout_s", c.wheels_timeout_s}});
  out << YAML::Key << "localization" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "target" << YAML::Value << c.localization_target;
  out << YAML::Key << "method" << YAML::Value << c.localization_method;
  out << YAML::EndMap;
  section("limits", {{"store_max_mb", c.store_max_mb},
                     {"max_telemetry_streams", static_cast<double>(c.max_telemetry_streams)},
                     {"max_plan_segments", static_cast<double>(c.max_plan_segments)},
                     {"audit_records_kept", static_cast<double>(c.audit_records_kept)}});
  out << YAML::Key << "security" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : {std::pair<const char*, std::string>{"tls_dir", c.security.tls_dir},
                             {"ca_file", c.security.tls_ca_file},
                             {"cert_file", c.security.tls_cert_file},
                             {"key_file", c.security.tls_key_file},
                             {"tokens_file", c.security.tokens_file}}) {
    if (!v.empty()) out << YAML::Key << k << YAML::Value << v;
  }
  out << YAML::Key << "insecure" << YAML::Value << c.security.insecure;
  out << YAML::Key << "insecure_name" << YAML::Value << c.security.insecure_name;
  out << YAML::Key << "insecure_role" << YAML::Value
      << std::string(api::RoleName(c.security.insecure_role));
  out << YAML::Key << "reload_interval_s" << YAML::Value << c.security.reload_interval_s;
  out << YAML::EndMap;
  const localization::FixGateConfig& g = c.fix_gate;
  section("fix_gate", {{"convergence_window", g.convergence_window},
                       {"converged_translation_m", g.converged_translation_m},
                       {"converged_rotation_rad", g.converged_rotation_rad},
                       {"converged_cost_change", g.converged_cost_change},
                       {"max_rms_m", g.max_rms_m},
                       {"min_inlier_ratio", g.min_inlier_ratio},
                       {"min_constraint_eigenvalue", g.min_constraint_eigenvalue},
                       {"min_constrained_directions", g.min_constrained_directions},
                       {"max_correction_m", g.max_correction_m},
                       {"max_correction_yaw_rad", g.max_correction_yaw_rad},
                       {"gate_position_m", g.gate_position_m},
                       {"gate_position_per_m", g.gate_position_per_m},
                       {"gate_yaw_rad", g.gate_yaw_rad},
                       {"fix_position_sigma_m", g.fix_position_sigma_m},
                       {"fix_rotation_sigma_rad", g.fix_rotation_sigma_rad}});
  section("health_policy", {{"max_distance_since_fix_m", c.health_policy.max_distance_since_fix_m},
                            {"max_position_sigma_m", c.health_policy.max_position_sigma_m},
                            {"max_yaw_sigma_rad", c.health_policy.max_yaw_sigma_rad}});
  section("sim_faults", {{"imu_silent_after_m", c.fault_imu_silent_after_m},
                         {"wheels_silent_after_m", c.fault_wheels_silent_after_m},
                         {"compass_silent_after_m", c.fault_compass_silent_after_m}});
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Status ParseStartPose(const std::string& text, RoverServerConfig& config) {
  double v[3];
  std::stringstream in(text);
  for (int i = 0; i < 3; ++i) {
    std::string part;
    if (!std::getline(in, part, ',')) {
      return InvalidArgument("--start-pose: '" + text + "' is not x,y,yaw (m, m, deg)");
    }
    try {
      size_t used = 0;
      v[i] = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      return InvalidArgument("--start-pose: '" + part + "' is not a number (in '" + text + "')");
    }
  }
  std::string rest;
  if (std::getline(in, rest)) {
    return InvalidArgument("--start-pose: '" + text + "' has more than 3 values");
  }
  config.start_x_m = v[0];
  config.start_y_m = v[1];
  config.start_yaw_deg = v[2];
  return Status::Ok();
}

}  // namespace terramesh::rover
