#include "ground_app/headless/robot_inputs.hpp"

#include <cmath>
#include <cstdio>

#include "common/core/pose.hpp"
#include "common/estimation/robot_log_streams.hpp"
#include "common/viz/plot.hpp"
#include "db/archive.hpp"
#include "ground_app/importer/bag_reader.hpp"

namespace terramesh::ground {

Result<estimation::RobotConfig> LoadRobot(const std::string& path,
                                          const std::vector<std::string>& topic_overrides) {
  estimation::RobotConfig robot;
  if (!path.empty()) {
    auto r = estimation::LoadRobotFile(path);
    if (!r.ok()) return r.error();
    robot = std::move(r).value();
  }
  for (const std::string& t : topic_overrides) {
    TM_RETURN_IF_ERROR(estimation::ApplyTopicOverride(t, robot));
  }
  return robot;
}

Result<RobotLog> ReadBagForRobot(const std::string& bag, estimation::RobotConfig& robot) {
  importer::BagReadOptions options;
  options.topics = robot.topics;
  auto log = importer::ReadBag(bag, options);
  if (!log.ok()) return log.error();
  if (Status s = estimation::ResolveMountings(*log, robot); !s.ok()) {
    return InvalidArgument(bag + ": " + s.error().message);
  }
  return log;
}

Result<RobotLog> LoadArchivedLog(const std::string& archive, int64_t mission_id, bool with_clouds) {
  db::ArchiveOptions o;
  o.create_if_missing = false;
  o.read_only = true;
  auto a = db::Archive::Open(archive, o);
  if (!a.ok()) return a.error();
  return a->LoadImportedLog(mission_id, with_clouds);
}

nlohmann::json TopicsJson(const RobotLog& log) {
  nlohmann::json out = nlohmann::json::array();
  for (const LogTopic& t : log.topics) {
    const double duration = static_cast<double>(t.last_stamp_ns - t.first_stamp_ns) * 1e-9;
    out.push_back(
        {{"topic", t.topic},
         {"type", t.message_type},
         {"role", t.role},
         {"messages", t.messages},
         {"imported", t.imported},
         {"first_stamp_ns", t.first_stamp_ns},
         {"last_stamp_ns", t.last_stamp_ns},
         {"duration_s", duration},
         {"rate_hz",
          duration > 0.0 && t.imported > 1 ? static_cast<double>(t.imported - 1) / duration : 0.0},
         {"non_monotone_stamps", t.non_monotone_stamps},
         {"frame_ids", t.frame_ids},
         {"bytes", t.bytes}});
  }
  return out;
}

namespace {

template <size_t N>
nlohmann::json Diagonal(const std::array<double, N>& a) {
  const size_t n = N == 9 ? 3 : 6;
  nlohmann::json d = nlohmann::json::array();
  for (size_t i = 0; i < n; ++i) d.push_back(a[i * n + i]);
  return d;
}

}  // namespace

nlohmann::json CovariancesJson(const RobotLog& log) {
  nlohmann::json c = nlohmann::json::object();
  if (!log.imu.empty()) {
    const ImuMessage& m = log.imu.front();
    c["imu"] = {{"frame_id", m.header.frame_id},
                {"orientation_diag", Diagonal(m.orientation_covariance)},
                {"angular_velocity_diag", Diagonal(m.angular_velocity_covariance)},
                {"linear_acceleration_diag", Diagonal(m.linear_acceleration_covariance)}};
  }
  if (!log.wheel_odometry.empty()) {
    const OdometryMessage& m = log.wheel_odometry.front();
    c["wheel_odometry"] = {{"frame_id", m.header.frame_id},
                           {"child_frame_id", m.child_frame_id},
                           {"pose_diag", Diagonal(m.pose_covariance)},
                           {"twist_diag", Diagonal(m.twist_covariance)}};
  }
  if (!log.gps.empty()) {
    const NavSatFixMessage& m = log.gps.front();
    c["gps"] = {{"frame_id", m.header.frame_id},
                {"position_diag", Diagonal(m.position_covariance)},
                {"covariance_type", m.covariance_type}};
  }
  if (!log.magnetometer.empty()) {
    c["magnetometer"] = {{"frame_id", log.magnetometer.front().header.frame_id},
                         {"field_diag", Diagonal(log.magnetometer.front().field_covariance)}};
  }
  return c;
}

nlohmann::json GatingJson(const estimation::TrackEstimate& est) {
  const estimation::Odometry3DStats& s = est.stats;
  const auto windows = [](const std::vector<estimation::GateWindow>& w) {
    nlohmann::json out = nlohmann::json::array();
    double total = 0.0;
    for (const auto& g : w) {
      out.push_back({{"start_s", g.start_s}, {"end_s", g.end_s}, {"samples", g.samples}});
      total += g.end_s - g.start_s;
    }
    return std::make_pair(out, total);
  };
  nlohmann::json dist = nlohmann::json::array();
  for (const estimation::DisturbanceWindow& w : est.disturbance_windows) {
    dist.push_back({{"start_s", w.start_s},
                    {"detected_s", w.detected_s},
                    {"end_s", w.end_s},
                    {"peak_mps2", w.peak_mps2},
                    {"threshold_mps2", w.threshold_mps2},
                    {"integrated", w.integrated},
                    {"displacement_m", w.displacement_m}});
  }
  const auto [gated, gated_s] = windows(est.gravity_gated_windows);
  const auto [stops, stopped_s] = windows(est.stopped_windows);
  const double samples = static_cast<double>(std::max<int64_t>(s.imu_samples, 1));
  return {
      {"gravity",
       {{"applied", s.gravity_applied},
        {"gated_norm", s.gravity_gated_norm},
        {"gated_innovation", s.gravity_gated_innovation},
        {"suspended", s.gravity_suspended},
        {"applied_fraction", static_cast<double>(s.gravity_applied) / samples},
        {"held_fraction", static_cast<double>(s.gravity_gated_norm + s.gravity_gated_innovation +
                                              s.gravity_suspended) /
                              samples},
        {"gated_windows", gated},
        {"gated_windows_s", gated_s}}},
      {"disturbance",
       {{"windows_integrated", s.disturbances},
        {"windows_detected_only", s.disturbances_detected_only},
        {"time_s", s.disturbance_s},
        {"time_fraction", est.duration_s > 0.0 ? s.disturbance_s / est.duration_s : 0.0},
        {"displacement_m", s.disturbance_displacement_m},
        {"saturated", s.disturbance_saturated},
        {"saturated_at_s", s.disturbance_saturated_at_s},
        {"windows", dist}}},
      {"heading",
       {{"readings", est.heading_readings},
        {"applied", est.heading_applied},
        {"skipped_rate", est.heading_skipped_rate},
        {"refused_policy", est.heading_refused_policy}}},
      {"zero_rate_updates", s.zero_rate_applied},
      {"stops", {{"windows", stops}, {"time_s", stopped_s}}},
      {"gps",
       {{"readings", est.gps_readings},
        {"applied", s.position_applied},
        {"gated", s.position_gated}}},
  };
}

Status WriteTrackPicture(const std::filesystem::path& png, const estimation::TrackEstimate& est,
                         const TrackPictureExtras& extras) {
  viz::Plot plot;
  plot.SetTitle(extras.title);
  plot.SetXLabel("x (east), m");
  plot.SetYLabel("y (north), m");
  plot.SetEqualAspect(true);
  std::vector<double> ex, ey, wx, wy, dx, dy, gx, gy, sx, sy, qx, qy;
  for (const estimation::TrackRow& r : est.rows) {
    ex.push_back(r.p_map.x());
    ey.push_back(r.p_map.y());
    wx.push_back(r.wheel_only_xy.x());
    wy.push_back(r.wheel_only_xy.y());
    qx.push_back(r.dead_reckoning_xy.x());
    qy.push_back(r.dead_reckoning_xy.y());
    if (r.gravity == 1 || r.gravity == 2) {
      gx.push_back(r.p_map.x());
      gy.push_back(r.p_map.y());
    }
    if (r.in_disturbance) {
      dx.push_back(r.p_map.x());
      dy.push_back(r.p_map.y());
    }
    if (r.stopped) {
      sx.push_back(r.p_map.x());
      sy.push_back(r.p_map.y());
    }
  }
  plot.AddLine("(v, w) wheel dead reckoning", wx, wy, viz::kMidGray, 1.0);
  plot.AddLine("wheel speed + gyro yaw", qx, qy, viz::kGreen, 1.0);
  if (!extras.wheel_odometry.empty()) {
    std::vector<double> ox, oy;
    for (const auto& p : extras.wheel_odometry) {
      ox.push_back(p.p_m.x());
      oy.push_back(p.p_m.y());
    }
    plot.AddLine("robot's odometry (its own pose)", ox, oy, viz::Rgb{150, 90, 200}, 1.0);
  }
  if (!extras.gps.empty()) {
    std::vector<double> px, py;
    for (const auto& p : extras.gps) {
      px.push_back(p.p_m.x());
      py.push_back(p.p_m.y());
    }
    plot.AddPoints("GPS", px, py, viz::kBlack, 1.5);
  }
  plot.AddLine("estimate", ex, ey, viz::kBlue, 2.0);
  if (!gx.empty()) plot.AddPoints("gravity gated", gx, gy, viz::kOrange, 2.0);
  if (!dx.empty()) plot.AddPoints("disturbance window", dx, dy, viz::kRed, 2.5);
  if (!sx.empty()) plot.AddPoints("stopped", sx, sy, viz::Rgb{0, 160, 160}, 3.0);
  viz::Canvas canvas(1100, 900);
  plot.Render(canvas);
  return canvas.WritePng(png);
}

Status WriteEvaluationPicture(const std::filesystem::path& png,
                              const estimation::TrajectoryEvaluation& ev,
                              const std::string& title) {
  viz::Plot plot;
  plot.SetTitle(title);
  plot.SetXLabel("x (east), m");
  plot.SetYLabel("y (north), m");
  plot.SetEqualAspect(true);
  std::vector<double> rx, ry, ex, ey;
  for (const Eigen::Vector3d& p : ev.reference_m) {
    rx.push_back(p.x());
    ry.push_back(p.y());
  }
  for (const Eigen::Vector3d& p : ev.estimate_aligned_m) {
    ex.push_back(p.x());
    ey.push_back(p.y());
  }
  plot.AddLine("reference", rx, ry, viz::kBlack, 1.5);
  plot.AddLine("estimate (2-D aligned)", ex, ey, viz::kBlue, 1.5);
  std::vector<double> sx{rx.front(), ex.front()}, sy{ry.front(), ey.front()};
  plot.AddPoints("start", sx, sy, viz::kGreen, 4.0);
  viz::Canvas canvas(1000, 850);
  plot.Render(canvas);
  return canvas.WritePng(png);
}

}  // namespace terramesh::ground
