#include "common/estimation/robot_log_streams.hpp"

#include <cmath>
#include <deque>
#include <map>
#include <set>
#include <sstream>

#include "common/core/pose.hpp"

namespace terramesh::estimation {
namespace {

double Seconds(int64_t ns, int64_t t0_ns) { return static_cast<double>(ns - t0_ns) * 1e-9; }

}  // namespace

Eigen::Vector3d GeodeticToEcef(double lat_deg, double lon_deg, double alt_m) {
  constexpr double a = 6378137.0;            // WGS84 semi-major axis, m
  constexpr double f = 1.0 / 298.257223563;  // flattening
  constexpr double e2 = f * (2.0 - f);
  const double lat = DegToRad(lat_deg), lon = DegToRad(lon_deg);
  const double s = std::sin(lat), c = std::cos(lat);
  const double n = a / std::sqrt(1.0 - e2 * s * s);
  return {(n + alt_m) * c * std::cos(lon), (n + alt_m) * c * std::sin(lon),
          (n * (1.0 - e2) + alt_m) * s};
}

Eigen::Vector3d GeodeticToEnu(double lat_deg, double lon_deg, double alt_m, double lat0_deg,
                              double lon0_deg, double alt0_m) {
  const Eigen::Vector3d d =
      GeodeticToEcef(lat_deg, lon_deg, alt_m) - GeodeticToEcef(lat0_deg, lon0_deg, alt0_m);
  const double lat0 = DegToRad(lat0_deg), lon0 = DegToRad(lon0_deg);
  const double sl = std::sin(lat0), cl = std::cos(lat0), so = std::sin(lon0), co = std::cos(lon0);
  Eigen::Matrix3d R;  // rows: east, north, up in ECEF
  R << -so, co, 0.0, -sl * co, -sl * so, cl, cl * co, cl * so, sl;
  return R * d;
}

Result<SensorMounting> StaticTransform(const RobotLog& log, const std::string& from,
                                       const std::string& to) {
  // Breadth-first over the static tree; each edge usable both ways.
  struct Edge {
    std::string next;
    Eigen::Isometry3d T;  // T_this_next
  };
  std::map<std::string, std::vector<Edge>> edges;
  for (const TransformMessage& t : log.transforms) {
    if (!t.is_static) continue;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = t.rotation.normalized().toRotationMatrix();
    T.translation() = t.translation_m;
    edges[t.header.frame_id].push_back({t.child_frame_id, T});
    edges[t.child_frame_id].push_back({t.header.frame_id, T.inverse()});
  }
  std::map<std::string, Eigen::Isometry3d> reached;
  std::deque<std::string> queue;
  reached[from] = Eigen::Isometry3d::Identity();
  queue.push_back(from);
  while (!queue.empty()) {
    const std::string f = queue.front();
    queue.pop_front();
    if (f == to) break;
    for (const Edge& e : edges[f]) {
      if (reached.count(e.next) != 0) continue;
      reached[e.next] = reached[f] * e.T;
      queue.push_back(e.next);
    }
  }
  const auto it = reached.find(to);
  if (it == reached.end()) {
    return NotFound("no static transform from '" + from + "' to '" + to +
                    "' in the bag's /tf_static (" + std::to_string(edges.size()) + " frames)");
  }
  SensorMounting m;
  m.q_base_sensor = Eigen::Quaterniond(it->second.linear()).normalized();
  m.t_base_sensor_m = it->second.translation();
  return m;
}

Status ResolveMountings(const RobotLog& log, RobotConfig& robot) {
  if (robot.imu.mounting.from_tf) {
    std::string frame = robot.imu.frame_id;
    if (!log.imu.empty()) frame = log.imu.front().header.frame_id;
    auto m = StaticTransform(log, robot.base_frame, frame);
    if (!m.ok()) return InvalidArgument("imu.mounting.from_tf: " + m.error().message);
    robot.imu.mounting = *m;
  }
  if (robot.gps.antenna.from_tf) {
    if (log.gps.empty()) return InvalidArgument("gps.antenna.from_tf: the log has no GPS fixes");
    auto m = StaticTransform(log, robot.base_frame, log.gps.front().header.frame_id);
    if (!m.ok()) return InvalidArgument("gps.antenna.from_tf: " + m.error().message);
    robot.gps.antenna = *m;
  }
  return Status::Ok();
}

Result<LogStreams> StreamsFromLog(const RobotLog& log, const RobotConfig& robot) {
  if (log.imu.empty()) {
    return InvalidArgument(log.source +
                           ": the log has no IMU messages (topics.imu of the robot "
                           "file, or --topic imu=/name)");
  }
  LogStreams out;
  out.t0_ns = log.imu.front().header.stamp_ns;  // of the first IMU message kept (below)
  for (const ImuMessage& m : log.imu) {
    if (m.angular_velocity_radps.allFinite() && m.linear_acceleration_mps2.allFinite()) {
      out.t0_ns = m.header.stamp_ns;
      break;
    }
  }
  const int64_t t0 = out.t0_ns;
  int64_t last_imu_ns = 0;
  for (size_t i = 0; i < log.imu.size(); ++i) {
    const ImuMessage& m = log.imu[i];
    if ((!out.streams.imu.empty() && m.header.stamp_ns <= last_imu_ns) ||
        !m.angular_velocity_radps.allFinite() || !m.linear_acceleration_mps2.allFinite()) {
      ++out.dropped_imu;
      continue;
    }
    last_imu_ns = m.header.stamp_ns;
    ImuInput in;
    in.t_s = Seconds(m.header.stamp_ns, t0);
    in.gyro_radps = m.angular_velocity_radps;
    in.accel_mps2 = m.linear_acceleration_mps2;
    if (m.has_orientation() && m.orientation.coeffs().allFinite() && m.orientation.norm() > 0.5) {
      in.q_world_imu = m.orientation.normalized();
    }
    out.streams.imu.push_back(in);
  }
  const auto add_wheel = [&](int64_t stamp_ns, double v, double w) -> Status {
    WheelReading r{Seconds(stamp_ns, t0), v, w};
    if (!out.streams.wheels.empty() && !(r.t_s > out.streams.wheels.back().t_s)) {
      ++out.dropped_wheels;
      return Status::Ok();
    }
    if (!std::isfinite(v) || !std::isfinite(w)) {
      ++out.dropped_wheels;
      return Status::Ok();
    }
    out.streams.wheels.push_back(r);
    return Status::Ok();
  };
  if (robot.wheels.source == WheelSource::kOdometry) {
    for (const OdometryMessage& m : log.wheel_odometry) {
      TM_RETURN_IF_ERROR(add_wheel(m.header.stamp_ns, m.linear_mps.x(), m.angular_radps.z()));
    }
  } else {
    for (const TwistMessage& m : log.twist) {
      TM_RETURN_IF_ERROR(add_wheel(m.header.stamp_ns, m.linear_mps.x(), m.angular_radps.z()));
    }
  }
  for (const OdometryMessage& m : log.wheel_odometry) {
    out.wheel_odometry.push_back(
        TrackPoint{Seconds(m.header.stamp_ns, t0), m.position_m, m.orientation.normalized()});
  }
  for (const NavSatFixMessage& m : log.gps) {
    if (m.status < 0 || !std::isfinite(m.latitude_deg) || !std::isfinite(m.longitude_deg) ||
        !std::isfinite(m.altitude_m)) {
      continue;
    }
    if (!out.has_gps_origin) {
      out.has_gps_origin = true;
      out.gps_origin_lla = Eigen::Vector3d(m.latitude_deg, m.longitude_deg, m.altitude_m);
    }
    PositionInput p;
    p.t_s = Seconds(m.header.stamp_ns, t0);
    if (!out.streams.gps.empty() && !(p.t_s > out.streams.gps.back().t_s)) continue;
    p.p_map = GeodeticToEnu(m.latitude_deg, m.longitude_deg, m.altitude_m, out.gps_origin_lla.x(),
                            out.gps_origin_lla.y(), out.gps_origin_lla.z());
    if (m.covariance_type > 0) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) p.covariance(r, c) = m.position_covariance[3 * r + c];
      }
    }
    out.streams.gps.push_back(p);
    out.gps_track.push_back(TrackPoint{p.t_s, p.p_map, std::nullopt});
  }
  return out;
}

}  // namespace terramesh::estimation
