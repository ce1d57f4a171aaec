#include "common/estimation/robot_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "common/core/pose.hpp"

namespace terramesh::estimation {
namespace {

constexpr double kDegPerSqrtHour = kPi / 180.0 / 60.0;       // deg/√h -> rad/√s
constexpr double kDegPerHour = kPi / 180.0 / 3600.0;         // deg/h -> rad/s
constexpr double kDegPerHourSqrtHour = kDegPerHour / 60.0;   // deg/h/√h -> rad/s/√s
constexpr double kDegPerHourSquared = kDegPerHour / 3600.0;  // deg/h² -> rad/s²
constexpr double kMicroG = 9.80665e-6;                       // µg -> m/s²

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A mapping being read: every key must be known; values are checked for type.
class Section {
 public:
  Section(YAML::Node node, std::string where) : node_(std::move(node)), where_(std::move(where)) {}

  bool present() const { return node_.IsDefined() && !node_.IsNull(); }
  const std::string& where() const { return where_; }

  Status Keys(const std::set<std::string>& allowed) const {
    if (!present()) return Status::Ok();
    if (!node_.IsMap()) return InvalidArgument(where_ + ": expected a mapping");
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (allowed.count(key) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        return InvalidArgument(Key(key) + ": unknown key (expected one of: " + list + ")");
      }
    }
    return Status::Ok();
  }

  Section Child(const std::string& key) const {
    return Section(present() ? node_[key] : YAML::Node(), Key(key));
  }
  bool Has(const std::string& key) const { return present() && node_[key].IsDefined(); }

  template <class T>
  Status Get(const std::string& key, T& out) const {
    if (!present()) return Status::Ok();
    const YAML::Node v = node_[key];
    if (!v.IsDefined()) return Status::Ok();
    try {
      out = v.as<T>();
    } catch (const YAML::Exception&) {
      const std::string got = v.IsScalar() ? "'" + v.Scalar() + "'" : "a non-scalar value";
      const char* expected = std::is_same_v<T, bool>          ? "true or false"
                             : std::is_same_v<T, std::string> ? "a string"
                                                              : "a number";
      return InvalidArgument(Key(key) + ": expected " + expected + ", got " + got);
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(out)) return InvalidArgument(Key(key) + ": not a finite number");
    }
    return Status::Ok();
  }

  // A number that must be >= 0 (or > 0).
  Status NonNegative(const std::string& key, double& out, bool positive = false) const {
    TM_RETURN_IF_ERROR(Get(key, out));
    if (out < 0.0 || (positive && out == 0.0)) {
      return InvalidArgument(Key(key) + ": " + Num(out) +
                             (positive ? " must be > 0" : " must be >= 0"));
    }
    return Status::Ok();
  }

  Status Vector(const std::string& key, int n, std::vector<double>& out) const {
    out.clear();
    if (!present() || !node_[key].IsDefined()) return Status::Ok();
    const YAML::Node v = node_[key];
    if (!v.IsSequence() || static_cast<int>(v.size()) != n) {
      return InvalidArgument(Key(key) + ": expected a list of " + std::to_string(n) + " numbers");
    }
    for (const auto& e : v) {
      try {
        out.push_back(e.as<double>());
      } catch (const YAML::Exception&) {
        return InvalidArgument(Key(key) + ": expected numbers, got '" +
                               (e.IsScalar() ? e.Scalar() : std::string("a non-scalar")) + "'");
      }
      if (!std::isfinite(out.back())) return InvalidArgument(Key(key) + ": not a finite number");
    }
    return Status::Ok();
  }

  std::string Key(const std::string& key) const { return where_ + "." + key; }

 private:
  YAML::Node node_;
  std::string where_;
};

template <class E>
Status Enum(const Section& s, const std::string& key,
            const std::vector<std::pair<std::string, E>>& names, E& out) {
  std::string text;
  TM_RETURN_IF_ERROR(s.Get(key, text));
  if (text.empty()) return Status::Ok();
  std::string list;
  for (const auto& [name, value] : names) {
    if (name == text) {
      out = value;
      return Status::Ok();
    }
    list += (list.empty() ? "" : ", ") + name;
  }
  return InvalidArgument(s.Key(key) + ": '" + text + "' (expected " + list + ")");
}

const std::vector<std::pair<std::string, HeadingSource>> kHeadingNames = {
    {"none", HeadingSource::kNone},
    {"compass", HeadingSource::kCompass},
    {"imu_orientation", HeadingSource::kImuOrientation}};
const std::vector<std::pair<std::string, CompassPolicy>> kPolicyNames = {
    {"stopped", CompassPolicy::kStopped},
    {"always", CompassPolicy::kAlways},
    {"never", CompassPolicy::kNever}};
const std::vector<std::pair<std::string, InitialAttitude>> kInitialNames = {
    {"still", InitialAttitude::kStill},
    {"imu_orientation", InitialAttitude::kImuOrientation},
    {"given", InitialAttitude::kGiven}};
const std::vector<std::pair<std::string, DisturbanceMode>> kDisturbanceNames = {
    {"off", DisturbanceMode::kOff},
    {"detect", DisturbanceMode::kDetect},
    {"integrate", DisturbanceMode::kIntegrate}};
const std::vector<std::pair<std::string, WheelSource>> kWheelNames = {
    {"odometry", WheelSource::kOdometry}, {"twist", WheelSource::kTwist}};

template <class E>
std::string_view NameOf(const std::vector<std::pair<std::string, E>>& names, E value) {
  for (const auto& [name, v] : names) {
    if (v == value) return name;
  }
  return "?";
}

Status ReadMounting(const Section& s, SensorMounting& m) {
  TM_RETURN_IF_ERROR(s.Keys({"rotation_wxyz", "rotation_rpy_deg", "translation_m", "from_tf"}));
  if (s.Has("rotation_wxyz") && s.Has("rotation_rpy_deg")) {
    return InvalidArgument(s.where() + ": give rotation_wxyz or rotation_rpy_deg, not both");
  }
  std::vector<double> v;
  TM_RETURN_IF_ERROR(s.Vector("rotation_wxyz", 4, v));
  if (!v.empty()) {
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > 1e-6) {
      return InvalidArgument(s.Key("rotation_wxyz") + ": not a unit quaternion (norm " +
                             Num(q.norm()) + ")");
    }
    m.q_base_sensor = q;
  }
  TM_RETURN_IF_ERROR(s.Vector("rotation_rpy_deg", 3, v));
  if (!v.empty()) {
    m.q_base_sensor = Eigen::Quaterniond(
        RotationFromRollPitchYaw(DegToRad(v[0]), DegToRad(v[1]), DegToRad(v[2])));
  }
  TM_RETURN_IF_ERROR(s.Vector("translation_m", 3, v));
  if (!v.empty()) m.t_base_sensor_m = Eigen::Vector3d(v[0], v[1], v[2]);
  return s.Get("from_tf", m.from_tf);
}

Status ReadInertial(const Section& s, InertialErrorModel& e) {
  TM_RETURN_IF_ERROR(s.Keys({"noise_density", "turn_on_bias_sigma", "bias_instability_sigma",
                             "bias_instability_tau_s", "bias_random_walk", "bias_ramp_sigma",
                             "scale_factor_sigma", "misalignment_sigma_rad"}));
  TM_RETURN_IF_ERROR(s.NonNegative("noise_density", e.noise_density));
  TM_RETURN_IF_ERROR(s.NonNegative("turn_on_bias_sigma", e.turn_on_bias_sigma));
  TM_RETURN_IF_ERROR(s.NonNegative("bias_instability_sigma", e.bias_instability_sigma));
  TM_RETURN_IF_ERROR(s.NonNegative("bias_instability_tau_s", e.bias_instability_tau_s, true));
  TM_RETURN_IF_ERROR(s.NonNegative("bias_random_walk", e.bias_random_walk));
  TM_RETURN_IF_ERROR(s.NonNegative("bias_ramp_sigma", e.bias_ramp_sigma));
  TM_RETURN_IF_ERROR(s.NonNegative("scale_factor_sigma", e.scale_factor_sigma));
  return s.NonNegative("misalignment_sigma_rad", e.misalignment_sigma_rad);
}

Status ReadAngle(const Section& s, const std::string& stem, double& out_rad) {
  if (s.Has(stem + "_rad") && s.Has(stem + "_deg")) {
    return InvalidArgument(s.where() + ": give " + stem + "_rad or " + stem + "_deg, not both");
  }
  TM_RETURN_IF_ERROR(s.NonNegative(stem + "_rad", out_rad));
  if (s.Has(stem + "_deg")) {
    double deg = 0.0;
    TM_RETURN_IF_ERROR(s.NonNegative(stem + "_deg", deg));
    out_rad = DegToRad(deg);
  }
  return Status::Ok();
}

Status Parse(const YAML::Node& root, const std::string& name, RobotConfig& c) {
  const Section top(root, name);
  if (!root.IsMap()) return InvalidArgument(name + ": expected a mapping at the top level");
  TM_RETURN_IF_ERROR(
      top.Keys({"name", "base_frame", "topics", "imu", "wheels", "heading", "gps", "estimator"}));
  TM_RETURN_IF_ERROR(top.Get("name", c.name));
  TM_RETURN_IF_ERROR(top.Get("base_frame", c.base_frame));

  const Section topics = top.Child("topics");
  if (topics.present()) {
    std::set<std::string> roles;
    for (const std::string_view r : kTopicRoles) roles.insert(std::string(r));
    TM_RETURN_IF_ERROR(topics.Keys(roles));
    for (const std::string& r : roles) {
      std::string t;
      if (!topics.Has(r)) continue;
      TM_RETURN_IF_ERROR(topics.Get(r, t));
      if (t.empty()) {
        c.topics.erase(r);
      } else {
        c.topics[r] = t;
      }
    }
  }

  const Section imu = top.Child("imu");
  TM_RETURN_IF_ERROR(imu.Keys({"frame_id", "mounting", "rate_hz", "gravity_mps2",
                               "vibration_accel_sigma_mps2", "gyro", "accel"}));
  TM_RETURN_IF_ERROR(imu.Get("frame_id", c.imu.frame_id));
  TM_RETURN_IF_ERROR(ReadMounting(imu.Child("mounting"), c.imu.mounting));
  TM_RETURN_IF_ERROR(imu.NonNegative("rate_hz", c.imu.rate_hz, true));
  TM_RETURN_IF_ERROR(imu.NonNegative("gravity_mps2", c.imu.gravity_mps2, true));
  TM_RETURN_IF_ERROR(
      imu.NonNegative("vibration_accel_sigma_mps2", c.imu.vibration_accel_sigma_mps2));
  TM_RETURN_IF_ERROR(ReadInertial(imu.Child("gyro"), c.imu.gyro));
  TM_RETURN_IF_ERROR(ReadInertial(imu.Child("accel"), c.imu.accel));

  const Section wheels = top.Child("wheels");
  TM_RETURN_IF_ERROR(
      wheels.Keys({"source", "rate_hz", "track_width_m", "speed_noise_mps", "scale_error_sigma",
                   "distance_noise_m2_per_m", "lateral_noise_m2_per_m", "slip"}));
  TM_RETURN_IF_ERROR(Enum(wheels, "source", kWheelNames, c.wheels.source));
  TM_RETURN_IF_ERROR(wheels.NonNegative("rate_hz", c.wheels.rate_hz, true));
  TM_RETURN_IF_ERROR(wheels.NonNegative("track_width_m", c.wheels.track_width_m, true));
  TM_RETURN_IF_ERROR(wheels.NonNegative("speed_noise_mps", c.wheels.speed_noise_mps));
  TM_RETURN_IF_ERROR(wheels.NonNegative("scale_error_sigma", c.wheels.scale_error_sigma));
  TM_RETURN_IF_ERROR(
      wheels.NonNegative("distance_noise_m2_per_m", c.wheels.distance_noise_m2_per_m));
  TM_RETURN_IF_ERROR(wheels.NonNegative("lateral_noise_m2_per_m", c.wheels.lateral_noise_m2_per_m));
  const Section slip = wheels.Child("slip");
  TM_RETURN_IF_ERROR(slip.Keys({"slip_flat", "slip_per_grade", "slip_per_roughness_m",
                                "slip_noise_sigma", "slip_noise_tau_s", "lateral_slide_gain",
                                "skid_factor", "yaw_noise_sigma", "max_slip"}));
  SlipSpec& sl = c.wheels.slip;
  TM_RETURN_IF_ERROR(slip.NonNegative("slip_flat", sl.slip_flat));
  TM_RETURN_IF_ERROR(slip.Get("slip_per_grade", sl.slip_per_grade));
  TM_RETURN_IF_ERROR(slip.NonNegative("slip_per_roughness_m", sl.slip_per_roughness_m));
  TM_RETURN_IF_ERROR(slip.NonNegative("slip_noise_sigma", sl.slip_noise_sigma));
  TM_RETURN_IF_ERROR(slip.NonNegative("slip_noise_tau_s", sl.slip_noise_tau_s, true));
  TM_RETURN_IF_ERROR(slip.NonNegative("lateral_slide_gain", sl.lateral_slide_gain));
  TM_RETURN_IF_ERROR(slip.NonNegative("skid_factor", sl.skid_factor, true));
  TM_RETURN_IF_ERROR(slip.NonNegative("yaw_noise_sigma", sl.yaw_noise_sigma));
  TM_RETURN_IF_ERROR(slip.NonNegative("max_slip", sl.max_slip, true));

  const Section heading = top.Child("heading");
  TM_RETURN_IF_ERROR(
      heading.Keys({"source", "sigma_rad", "sigma_deg", "policy", "max_rate_hz", "compass_model"}));
  TM_RETURN_IF_ERROR(Enum(heading, "source", kHeadingNames, c.heading.source));
  TM_RETURN_IF_ERROR(ReadAngle(heading, "sigma", c.heading.sigma_rad));
  TM_RETURN_IF_ERROR(Enum(heading, "policy", kPolicyNames, c.heading.policy));
  TM_RETURN_IF_ERROR(heading.NonNegative("max_rate_hz", c.heading.max_rate_hz));
  const Section cm = heading.Child("compass_model");
  TM_RETURN_IF_ERROR(cm.Keys({"noise_sigma_rad", "bias_sigma_rad", "motor_disturbance_sigma_rad",
                              "motor_disturbance_tau_s", "rate_hz"}));
  TM_RETURN_IF_ERROR(cm.NonNegative("noise_sigma_rad", c.heading.noise_sigma_rad));
  TM_RETURN_IF_ERROR(cm.NonNegative("bias_sigma_rad", c.heading.bias_sigma_rad));
  TM_RETURN_IF_ERROR(
      cm.NonNegative("motor_disturbance_sigma_rad", c.heading.motor_disturbance_sigma_rad));
  TM_RETURN_IF_ERROR(
      cm.NonNegative("motor_disturbance_tau_s", c.heading.motor_disturbance_tau_s, true));
  TM_RETURN_IF_ERROR(cm.NonNegative("rate_hz", c.heading.rate_hz, true));

  const Section gps = top.Child("gps");
  TM_RETURN_IF_ERROR(gps.Keys({"antenna", "fuse", "sigma_m", "gate_nis"}));
  TM_RETURN_IF_ERROR(ReadMounting(gps.Child("antenna"), c.gps.antenna));
  TM_RETURN_IF_ERROR(gps.Get("fuse", c.gps.fuse));
  TM_RETURN_IF_ERROR(gps.NonNegative("sigma_m", c.gps.sigma_m));
  TM_RETURN_IF_ERROR(gps.NonNegative("gate_nis", c.gps.gate_nis));

  const Section est = top.Child("estimator");
  TM_RETURN_IF_ERROR(
      est.Keys({"initial_attitude", "still_window_s", "still_gyro_radps", "still_accel_mps2",
                "moving_start_tilt_sigma_rad", "moving_start_tilt_sigma_deg", "initial_rpy_rad",
                "initial_rpy_deg", "disturbance", "disturbance_sigmas", "disturbance_max_fraction",
                "zero_rate_updates", "gravity_gate_mps2", "gravity_direction_noise_density",
                "fuse_gravity", "fuse_heading", "compensate_motion_acceleration"}));
  EstimatorSpec& e = c.estimator;
  TM_RETURN_IF_ERROR(Enum(est, "initial_attitude", kInitialNames, e.initial_attitude));
  TM_RETURN_IF_ERROR(est.NonNegative("still_window_s", e.still_window_s, true));
  TM_RETURN_IF_ERROR(est.NonNegative("still_gyro_radps", e.still_gyro_radps));
  TM_RETURN_IF_ERROR(est.NonNegative("still_accel_mps2", e.still_accel_mps2));
  TM_RETURN_IF_ERROR(ReadAngle(est, "moving_start_tilt_sigma", e.moving_start_tilt_sigma_rad));
  if (est.Has("initial_rpy_rad") && est.Has("initial_rpy_deg")) {
    return InvalidArgument(est.where() + ": give initial_rpy_rad or initial_rpy_deg, not both");
  }
  std::vector<double> v;
  TM_RETURN_IF_ERROR(est.Vector("initial_rpy_rad", 3, v));
  if (!v.empty()) e.initial_rpy_rad = Eigen::Vector3d(v[0], v[1], v[2]);
  TM_RETURN_IF_ERROR(est.Vector("initial_rpy_deg", 3, v));
  if (!v.empty())
    e.initial_rpy_rad = Eigen::Vector3d(DegToRad(v[0]), DegToRad(v[1]), DegToRad(v[2]));
  TM_RETURN_IF_ERROR(Enum(est, "disturbance", kDisturbanceNames, e.disturbance));
  TM_RETURN_IF_ERROR(est.NonNegative("disturbance_sigmas", e.disturbance_sigmas));
  TM_RETURN_IF_ERROR(est.NonNegative("disturbance_max_fraction", e.disturbance_max_fraction, true));
  TM_RETURN_IF_ERROR(est.Get("zero_rate_updates", e.zero_rate_updates));
  TM_RETURN_IF_ERROR(est.NonNegative("gravity_gate_mps2", e.gravity_gate_mps2, true));
  TM_RETURN_IF_ERROR(
      est.NonNegative("gravity_direction_noise_density", e.gravity_direction_noise_density, true));
  TM_RETURN_IF_ERROR(est.Get("fuse_gravity", e.fuse_gravity));
  TM_RETURN_IF_ERROR(est.Get("fuse_heading", e.fuse_heading));
  TM_RETURN_IF_ERROR(est.Get("compensate_motion_acceleration", e.compensate_motion_acceleration));
  return Status::Ok();
}

void EmitVector(YAML::Emitter& out, const std::vector<double>& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out << Num(x);
  out << YAML::EndSeq;
}

void EmitMounting(YAML::Emitter& out, const SensorMounting& m) {
  out << YAML::BeginMap;
  out << YAML::Key << "rotation_wxyz" << YAML::Value;
  EmitVector(out,
             {m.q_base_sensor.w(), m.q_base_sensor.x(), m.q_base_sensor.y(), m.q_base_sensor.z()});
  out << YAML::Key << "translation_m" << YAML::Value;
  EmitVector(out, {m.t_base_sensor_m.x(), m.t_base_sensor_m.y(), m.t_base_sensor_m.z()});
  out << YAML::Key << "from_tf" << YAML::Value << m.from_tf;
  out << YAML::EndMap;
}

void EmitInertial(YAML::Emitter& out, const InertialErrorModel& e) {
  out << YAML::BeginMap;
  out << YAML::Key << "noise_density" << YAML::Value << Num(e.noise_density);
  out << YAML::Key << "turn_on_bias_sigma" << YAML::Value << Num(e.turn_on_bias_sigma);
  out << YAML::Key << "bias_instability_sigma" << YAML::Value << Num(e.bias_instability_sigma);
  out << YAML::Key << "bias_instability_tau_s" << YAML::Value << Num(e.bias_instability_tau_s);
  out << YAML::Key << "bias_random_walk" << YAML::Value << Num(e.bias_random_walk);
  out << YAML::Key << "bias_ramp_sigma" << YAML::Value << Num(e.bias_ramp_sigma);
  out << YAML::Key << "scale_factor_sigma" << YAML::Value << Num(e.scale_factor_sigma);
  out << YAML::Key << "misalignment_sigma_rad" << YAML::Value << Num(e.misalignment_sigma_rad);
  out << YAML::EndMap;
}

bool SameQuaternion(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.coeffs() == b.coeffs();
}

}  // namespace

bool SensorMounting::IsIdentity() const {
  return !from_tf && q_base_sensor.coeffs() == Eigen::Quaterniond::Identity().coeffs() &&
         t_base_sensor_m.isZero(0.0);
}

bool operator==(const SensorMounting& a, const SensorMounting& b) {
  return SameQuaternion(a.q_base_sensor, b.q_base_sensor) &&
         a.t_base_sensor_m == b.t_base_sensor_m && a.from_tf == b.from_tf;
}

bool operator==(const ImuSpec& a, const ImuSpec& b) {
  return a.frame_id == b.frame_id && a.mounting == b.mounting && a.rate_hz == b.rate_hz &&
         a.gravity_mps2 == b.gravity_mps2 && a.gyro == b.gyro && a.accel == b.accel &&
         a.vibration_accel_sigma_mps2 == b.vibration_accel_sigma_mps2;
}

bool operator==(const GpsSpec& a, const GpsSpec& b) {
  return a.antenna == b.antenna && a.fuse == b.fuse && a.sigma_m == b.sigma_m &&
         a.gate_nis == b.gate_nis;
}

bool operator==(const EstimatorSpec& a, const EstimatorSpec& b) {
  return a.initial_attitude == b.initial_attitude && a.still_window_s == b.still_window_s &&
         a.still_gyro_radps == b.still_gyro_radps && a.still_accel_mps2 == b.still_accel_mps2 &&
         a.moving_start_tilt_sigma_rad == b.moving_start_tilt_sigma_rad &&
         a.initial_rpy_rad == b.initial_rpy_rad && a.disturbance == b.disturbance &&
         a.disturbance_sigmas == b.disturbance_sigmas &&
         a.disturbance_max_fraction == b.disturbance_max_fraction &&
         a.zero_rate_updates == b.zero_rate_updates && a.gravity_gate_mps2 == b.gravity_gate_mps2 &&
         a.gravity_direction_noise_density == b.gravity_direction_noise_density &&
         a.fuse_gravity == b.fuse_gravity && a.fuse_heading == b.fuse_heading &&
         a.compensate_motion_acceleration == b.compensate_motion_acceleration;
}

bool operator==(const RobotConfig& a, const RobotConfig& b) {
  return a.name == b.name && a.base_frame == b.base_frame && a.topics == b.topics &&
         a.imu == b.imu && a.wheels == b.wheels && a.heading == b.heading && a.gps == b.gps &&
         a.estimator == b.estimator;
}

InertialErrorModel ImuSpec::Imu300Gyro() {
  // The simulator's IMU300 preset (common/sim MakeImuPreset, docs/guidance.md §3).
  InertialErrorModel g;
  g.noise_density = 2.25 * kDegPerSqrtHour;
  g.bias_instability_sigma = 3.0 * kDegPerHour;
  g.bias_instability_tau_s = 300.0;
  g.bias_random_walk = 10.5 * kDegPerHourSqrtHour;
  g.bias_ramp_sigma = 111.0 * kDegPerHourSquared;
  g.scale_factor_sigma = 0.003;
  g.misalignment_sigma_rad = DegToRad(0.05);
  return g;
}

InertialErrorModel ImuSpec::Imu300Accel() {
  InertialErrorModel a;
  a.noise_density = 300.0 * kMicroG;
  a.turn_on_bias_sigma = 1000.0 * kMicroG;
  a.bias_instability_sigma = 200.0 * kMicroG;
  a.bias_instability_tau_s = 300.0;
  a.scale_factor_sigma = 0.003;
  a.misalignment_sigma_rad = DegToRad(0.05);
  return a;
}

Status RobotConfig::Validate() const {
  for (const auto& [role, topic] : topics) {
    bool known = false;
    for (const std::string_view r : kTopicRoles) known = known || r == role;
    if (!known) return InvalidArgument("topics." + role + ": unknown role");
    if (topic.empty() || topic.front() != '/') {
      return InvalidArgument("topics." + role + ": '" + topic + "' is not a topic name (/...)");
    }
  }
  if (base_frame.empty()) return InvalidArgument("base_frame: empty");
  if (heading.source != HeadingSource::kNone && !(heading.sigma_rad > 0.0)) {
    return InvalidArgument("heading.sigma_rad: " + Num(heading.sigma_rad) + " must be > 0");
  }
  if (!(imu.gyro.noise_density > 0.0)) {
    return InvalidArgument("imu.gyro.noise_density: must be > 0 (the filter's process noise)");
  }
  if (estimator.initial_attitude == InitialAttitude::kImuOrientation && imu.mounting.from_tf) {
    // Fine: resolved at import. Nothing to check here.
  }
  return OdometryConfigFor(*this).Validate();
}

RobotConfig SimulatedRoverConfig() {
  RobotConfig c;
  c.estimator.disturbance = DisturbanceMode::kIntegrate;
  c.estimator.zero_rate_updates = false;
  return c;
}

Result<RobotConfig> ParseRobotYaml(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(name + ": not YAML: " + e.msg + " (line " +
                           std::to_string(e.mark.line + 1) + ")");
  }
  RobotConfig c;
  try {
    TM_RETURN_IF_ERROR(Parse(root, name, c));
  } catch (const YAML::Exception& e) {
    return InvalidArgument(name + ": " + e.msg);
  }
  if (Status s = c.Validate(); !s.ok()) {
    return InvalidArgument(name + ": " + s.error().message);
  }
  return c;
}

Result<RobotConfig> LoadRobotFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open the robot file");
  std::ostringstream s;
  s << in.rdbuf();
  return ParseRobotYaml(s.str(), path.string());
}

std::string ToYaml(const RobotConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << c.name;
  out << YAML::Key << "base_frame" << YAML::Value << c.base_frame;
  out << YAML::Key << "topics" << YAML::Value << YAML::BeginMap;
  for (const std::string_view r : kTopicRoles) {
    const auto it = c.topics.find(std::string(r));
    out << YAML::Key << std::string(r) << YAML::Value
        << (it == c.topics.end() ? std::string() : it->second);
  }
  out << YAML::EndMap;
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "frame_id" << YAML::Value << c.imu.frame_id;
  out << YAML::Key << "mounting" << YAML::Value;
  EmitMounting(out, c.imu.mounting);
  out << YAML::Key << "rate_hz" << YAML::Value << Num(c.imu.rate_hz);
  out << YAML::Key << "gravity_mps2" << YAML::Value << Num(c.imu.gravity_mps2);
  out << YAML::Key << "vibration_accel_sigma_mps2" << YAML::Value
      << Num(c.imu.vibration_accel_sigma_mps2);
  out << YAML::Key << "gyro" << YAML::Value;
  EmitInertial(out, c.imu.gyro);
  out << YAML::Key << "accel" << YAML::Value;
  EmitInertial(out, c.imu.accel);
  out << YAML::EndMap;

  const WheelSpec& w = c.wheels;
  out << YAML::Key << "wheels" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "source" << YAML::Value << std::string(ToString(w.source));
  out << YAML::Key << "rate_hz" << YAML::Value << Num(w.rate_hz);
  out << YAML::Key << "track_width_m" << YAML::Value << Num(w.track_width_m);
  out << YAML::Key << "speed_noise_mps" << YAML::Value << Num(w.speed_noise_mps);
  out << YAML::Key << "scale_error_sigma" << YAML::Value << Num(w.scale_error_sigma);
  out << YAML::Key << "distance_noise_m2_per_m" << YAML::Value << Num(w.distance_noise_m2_per_m);
  out << YAML::Key << "lateral_noise_m2_per_m" << YAML::Value << Num(w.lateral_noise_m2_per_m);
  out << YAML::Key << "slip" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "slip_flat" << YAML::Value << Num(w.slip.slip_flat);
  out << YAML::Key << "slip_per_grade" << YAML::Value << Num(w.slip.slip_per_grade);
  out << YAML::Key << "slip_per_roughness_m" << YAML::Value << Num(w.slip.slip_per_roughness_m);
  out << YAML::Key << "slip_noise_sigma" << YAML::Value << Num(w.slip.slip_noise_sigma);
  out << YAML::Key << "slip_noise_tau_s" << YAML::Value << Num(w.slip.slip_noise_tau_s);
  out << YAML::Key << "lateral_slide_gain" << YAML::Value << Num(w.slip.lateral_slide_gain);
  out << YAML::Key << "skid_factor" << YAML::Value << Num(w.slip.skid_factor);
  out << YAML::Key << "yaw_noise_sigma" << YAML::Value << Num(w.slip.yaw_noise_sigma);
  out << YAML::Key << "max_slip" << YAML::Value << Num(w.slip.max_slip);
  out << YAML::EndMap << YAML::EndMap;

  const HeadingSpec& h = c.heading;
  out << YAML::Key << "heading" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "source" << YAML::Value << std::string(ToString(h.source));
  out << YAML::Key << "sigma_rad" << YAML::Value << Num(h.sigma_rad);
  out << YAML::Key << "policy" << YAML::Value << std::string(estimation::ToString(h.policy));
  out << YAML::Key << "max_rate_hz" << YAML::Value << Num(h.max_rate_hz);
  out << YAML::Key << "compass_model" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "noise_sigma_rad" << YAML::Value << Num(h.noise_sigma_rad);
  out << YAML::Key << "bias_sigma_rad" << YAML::Value << Num(h.bias_sigma_rad);
  out << YAML::Key << "motor_disturbance_sigma_rad" << YAML::Value
      << Num(h.motor_disturbance_sigma_rad);
  out << YAML::Key << "motor_disturbance_tau_s" << YAML::Value << Num(h.motor_disturbance_tau_s);
  out << YAML::Key << "rate_hz" << YAML::Value << Num(h.rate_hz);
  out << YAML::EndMap << YAML::EndMap;

  out << YAML::Key << "gps" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "antenna" << YAML::Value;
  EmitMounting(out, c.gps.antenna);
  out << YAML::Key << "fuse" << YAML::Value << c.gps.fuse;
  out << YAML::Key << "sigma_m" << YAML::Value << Num(c.gps.sigma_m);
  out << YAML::Key << "gate_nis" << YAML::Value << Num(c.gps.gate_nis);
  out << YAML::EndMap;

  const EstimatorSpec& e = c.estimator;
  out << YAML::Key << "estimator" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "initial_attitude" << YAML::Value
      << std::string(ToString(e.initial_attitude));
  out << YAML::Key << "still_window_s" << YAML::Value << Num(e.still_window_s);
  out << YAML::Key << "still_gyro_radps" << YAML::Value << Num(e.still_gyro_radps);
  out << YAML::Key << "still_accel_mps2" << YAML::Value << Num(e.still_accel_mps2);
  out << YAML::Key << "moving_start_tilt_sigma_rad" << YAML::Value
      << Num(e.moving_start_tilt_sigma_rad);
  out << YAML::Key << "initial_rpy_rad" << YAML::Value;
  EmitVector(out, {e.initial_rpy_rad.x(), e.initial_rpy_rad.y(), e.initial_rpy_rad.z()});
  out << YAML::Key << "disturbance" << YAML::Value << std::string(ToString(e.disturbance));
  out << YAML::Key << "disturbance_sigmas" << YAML::Value << Num(e.disturbance_sigmas);
  out << YAML::Key << "disturbance_max_fraction" << YAML::Value << Num(e.disturbance_max_fraction);
  out << YAML::Key << "zero_rate_updates" << YAML::Value << e.zero_rate_updates;
  out << YAML::Key << "gravity_gate_mps2" << YAML::Value << Num(e.gravity_gate_mps2);
  out << YAML::Key << "gravity_direction_noise_density" << YAML::Value
      << Num(e.gravity_direction_noise_density);
  out << YAML::Key << "fuse_gravity" << YAML::Value << e.fuse_gravity;
  out << YAML::Key << "fuse_heading" << YAML::Value << e.fuse_heading;
  out << YAML::Key << "compensate_motion_acceleration" << YAML::Value
      << e.compensate_motion_acceleration;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Status ApplyTopicOverride(const std::string& text, RobotConfig& config) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return InvalidArgument("--topic '" + text + "': expected ROLE=/topic");
  }
  const std::string role = text.substr(0, eq);
  const std::string topic = text.substr(eq + 1);
  bool known = false;
  std::string list;
  for (const std::string_view r : kTopicRoles) {
    known = known || r == role;
    list += (list.empty() ? "" : ", ") + std::string(r);
  }
  if (!known) {
    return InvalidArgument("--topic '" + text + "': unknown role '" + role + "' (expected " + list +
                           ")");
  }
  if (topic.empty() || topic.front() != '/') {
    return InvalidArgument("--topic '" + text + "': '" + topic + "' is not a topic name (/...)");
  }
  config.topics[role] = topic;
  return Status::Ok();
}

QuaternionKfConfig FilterConfigFor(const ImuSpec& imu) {
  QuaternionKfConfig f;
  const InertialErrorModel& g = imu.gyro;
  f.gravity_mps2 = imu.gravity_mps2;
  f.gyro_noise_density = std::max(g.noise_density, 1e-6);
  const double instability_rw =
      g.bias_instability_sigma * std::sqrt(2.0 / g.bias_instability_tau_s);
  f.gyro_bias_random_walk =
      std::sqrt(g.bias_random_walk * g.bias_random_walk + instability_rw * instability_rw +
                g.bias_ramp_sigma * g.bias_ramp_sigma * 600.0);
  f.gyro_bias_random_walk = std::max(f.gyro_bias_random_walk, 1e-8);
  constexpr double kHalfDegPerHour = 0.5 * kPi / 180.0 / 3600.0;
  f.initial_bias_sigma_radps = std::sqrt(g.turn_on_bias_sigma * g.turn_on_bias_sigma +
                                         g.bias_instability_sigma * g.bias_instability_sigma) +
                               kHalfDegPerHour;
  return f;
}

Odometry3DConfig OdometryConfigFor(const RobotConfig& robot) {
  Odometry3DConfig o;
  o.filter = FilterConfigFor(robot.imu);
  const EstimatorSpec& e = robot.estimator;
  o.filter.gravity_gate_mps2 = e.gravity_gate_mps2;
  o.filter.gravity_direction_noise_density = e.gravity_direction_noise_density;
  o.filter.distance_noise_m2_per_m = robot.wheels.distance_noise_m2_per_m;
  o.filter.lateral_noise_m2_per_m = robot.wheels.lateral_noise_m2_per_m;
  o.compass_policy = robot.heading.policy;
  o.compass_sigma_rad = robot.heading.sigma_rad > 0.0 ? robot.heading.sigma_rad : 0.0175;
  o.still_gyro_radps = e.still_gyro_radps;
  o.still_accel_mps2 = e.still_accel_mps2;
  o.compensate_motion_acceleration = e.compensate_motion_acceleration;
  o.integrate_disturbances = e.disturbance == DisturbanceMode::kIntegrate;
  o.detect_disturbances = e.disturbance == DisturbanceMode::kDetect;
  o.disturbance_sigmas = e.disturbance_sigmas;
  o.disturbance_max_fraction = e.disturbance_max_fraction;
  const InertialErrorModel& a = robot.imu.accel;
  o.disturbance_accel_noise_density = std::max(a.noise_density, 1e-6);
  o.disturbance_accel_bias_mps2 = std::hypot(a.turn_on_bias_sigma, a.bias_instability_sigma);
  o.vibration_accel_sigma_mps2 = robot.imu.vibration_accel_sigma_mps2;
  o.filter.vibration_accel_sigma_mps2 = robot.imu.vibration_accel_sigma_mps2;
  o.wheel_speed_sigma_mps = robot.wheels.speed_noise_mps;
  o.wheel_slip_sigma = robot.wheels.slip.slip_flat + robot.wheels.slip.slip_noise_sigma +
                       robot.wheels.scale_error_sigma;
  o.zero_rate_updates = e.zero_rate_updates;
  o.gravity_updates = e.fuse_gravity;
  return o;
}

std::string_view ToString(HeadingSource source) { return NameOf(kHeadingNames, source); }
std::string_view ToString(InitialAttitude a) { return NameOf(kInitialNames, a); }
std::string_view ToString(DisturbanceMode m) { return NameOf(kDisturbanceNames, m); }
std::string_view ToString(WheelSource s) { return NameOf(kWheelNames, s); }

}  // namespace terramesh::estimation
