// `ground_app estimate`: 3D odometry over recorded logs (docs/estimation.md §6).
//   estimate --imu IMU.csv [--wheels WHEELS.csv] [--compass stopped|always|never]
//            [--out EST.csv] [--initial-yaw-from-reference] [--json]
// IMU.csv: t_s, gyr_{x,y,z}_radps, acc_{x,y,z}_mps2 [, heading_rad] [, ref_qw..ref_qz]
// [, movement]; WHEELS.csv: t_s, v_mps, omega_radps. With a reference, the RMSE of the total,
// heading and inclination error as BROAD defines them is printed.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>
#include <vector>

#include "common/core/pose.hpp"
#include "common/estimation/imu_log.hpp"
#include "common/estimation/log_estimator.hpp"
#include "common/estimation/robot_log_streams.hpp"
#include "common/estimation/track_estimator.hpp"
#include "common/estimation/trajectory_eval.hpp"
#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/json_util.hpp"
#include "ground_app/headless/robot_inputs.hpp"

namespace terramesh::ground {
namespace {

struct EstimateOptions {
  std::string imu;
  std::string wheels;
  std::string compass = "stopped";
  std::string out;
  bool initial_yaw_from_reference = false;
  bool json = false;
  // The robot pipeline (docs/estimation.md §7).
  std::string robot;
  std::vector<std::string> topics;
  std::string bag;
  std::string archive;
  int64_t mission = -1;
  std::string gps;
  std::string picture;
  bool compass_given = false;
  std::string heading;
  std::string disturbance;
};

nlohmann::json Xy(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// The robot pipeline: robot file, inputs from a bag, an imported mission or CSVs.
void RunRobotEstimate(const EstimateOptions& o, CommandContext& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  auto robot = LoadRobot(o.robot, o.topics);
  if (!robot.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, robot.error());
    return;
  }
  if (o.compass_given) {
    auto policy = estimation::ParseCompassPolicy(o.compass);
    if (!policy.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput,
               InvalidArgument("--compass: " + policy.error().message));
      return;
    }
    robot->heading.policy = *policy;
  }
  if (!o.heading.empty()) {
    robot->heading.source = o.heading == "none"      ? estimation::HeadingSource::kNone
                            : o.heading == "compass" ? estimation::HeadingSource::kCompass
                                                     : estimation::HeadingSource::kImuOrientation;
  }
  if (!o.disturbance.empty()) {
    robot->estimator.disturbance = o.disturbance == "off" ? estimation::DisturbanceMode::kOff
                                   : o.disturbance == "detect"
                                       ? estimation::DisturbanceMode::kDetect
                                       : estimation::DisturbanceMode::kIntegrate;
  }
  ctx.Progress(o.json, 0.0, "reading");
  estimation::SensorStreams streams;
  std::vector<estimation::TrackPoint> wheel_pose, gps_track;
  std::string input;
  int64_t dropped_imu = 0, dropped_wheels = 0;
  if (!o.bag.empty() || !o.archive.empty()) {
    Result<RobotLog> log = !o.bag.empty() ? ReadBagForRobot(o.bag, *robot)
                                          : LoadArchivedLog(o.archive, o.mission, false);
    if (!log.ok()) {
      ctx.Fail(o.json, ExitCodeFor(log.error()), log.error());
      return;
    }
    if (o.bag.empty()) {
      if (Status s = estimation::ResolveMountings(*log, *robot); !s.ok()) {
        ctx.Fail(o.json, ExitCode::kBadInput, s.error());
        return;
      }
    }
    auto ls = estimation::StreamsFromLog(*log, *robot);
    if (!ls.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, ls.error());
      return;
    }
    streams = std::move(ls->streams);
    dropped_imu = ls->dropped_imu;
    dropped_wheels = ls->dropped_wheels;
    wheel_pose = std::move(ls->wheel_odometry);
    gps_track = std::move(ls->gps_track);
    input = !o.bag.empty() ? o.bag : o.archive + " mission " + std::to_string(o.mission);
  } else {
    Result<estimation::ImuLog> log = estimation::ReadImuCsv(o.imu);
    if (!log.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, log.error());
      return;
    }
    std::vector<estimation::WheelReading> wheels;
    if (!o.wheels.empty()) {
      auto w = estimation::ReadWheelCsv(o.wheels);
      if (!w.ok()) {
        ctx.Fail(o.json, ExitCode::kBadInput, w.error());
        return;
      }
      wheels = std::move(w).value();
    }
    streams = estimation::StreamsFromImuLog(*log, wheels);
    if (!o.gps.empty()) {
      auto g = estimation::ReadTrackCsv(o.gps);
      if (!g.ok()) {
        ctx.Fail(o.json, ExitCode::kBadInput, g.error());
        return;
      }
      gps_track = *g;
      for (const auto& p : *g) {
        estimation::PositionInput fix;
        fix.t_s = p.t_s;
        fix.p_map = p.p_m;
        streams.gps.push_back(fix);
      }
    }
    input = o.imu;
  }
  ctx.Progress(o.json, 0.3, "estimating");
  auto est = estimation::EstimateTrack(streams, *robot);
  if (!est.ok()) {
    ctx.Fail(o.json, ExitCodeFor(est.error()), est.error());
    return;
  }
  std::vector<estimation::TrackPoint> track, dead_reckoning, wheel_only;
  for (const estimation::TrackRow& r : est->rows) {
    track.push_back(estimation::TrackPoint{r.t_s, r.p_map, r.q_map_base});
    dead_reckoning.push_back(estimation::TrackPoint{
        r.t_s, Eigen::Vector3d(r.dead_reckoning_xy.x(), r.dead_reckoning_xy.y(), 0.0), {}});
    wheel_only.push_back(estimation::TrackPoint{
        r.t_s, Eigen::Vector3d(r.wheel_only_xy.x(), r.wheel_only_xy.y(), 0.0), {}});
  }
  if (!o.out.empty()) {
    ctx.Progress(o.json, 0.8, "writing");
    if (Status s = estimation::WriteTrackCsv(o.out, track); !s.ok()) {
      ctx.Fail(o.json, ExitCode::kFailure, s.error());
      return;
    }
  }
  // Against the GPS, when the log has one.
  nlohmann::json against_gps;
  std::ostringstream gps_text;
  if (gps_track.size() >= 3) {
    const std::pair<const char*, const std::vector<estimation::TrackPoint>*> tracks[] = {
        {"estimate", &track},
        {"wheel_speed_gyro_yaw", &dead_reckoning},
        {"wheel_dead_reckoning", &wheel_only},
        {"robot_odometry", &wheel_pose}};
    for (const auto& [name, tr] : tracks) {
      if (tr->size() < 2) continue;
      auto ev = estimation::EvaluateTrajectory(*tr, gps_track);
      if (!ev.ok()) continue;
      against_gps[name] = {
          {"ate_2d_rmse_m", ev->ate_2d.rmse_m},
          {"ate_2d_percent", 100.0 * ev->ate_2d.rmse_m / std::max(ev->distance_m, 1e-9)},
          {"distance_m", ev->distance_m}};
      gps_text << "  " << name << ": ATE (2-D aligned) " << std::setprecision(3)
               << ev->ate_2d.rmse_m << " m over " << ev->distance_m << " m\n";
    }
  }
  if (!o.picture.empty()) {
    ctx.Progress(o.json, 0.9, "picture");
    TrackPictureExtras extras;
    extras.wheel_odometry = wheel_pose;
    extras.gps = gps_track;
    std::ostringstream t;
    t << robot->name << ": " << std::fixed << std::setprecision(1) << est->stats.distance_m
      << " m; gravity held " << std::setprecision(0)
      << 100.0 *
             static_cast<double>(est->stats.gravity_gated_norm + est->stats.gravity_suspended +
                                 est->stats.gravity_gated_innovation) /
             static_cast<double>(std::max<int64_t>(est->stats.imu_samples, 1))
      << " %, disturbance " << est->stats.disturbance_s << " s";
    extras.title = t.str();
    if (Status s = WriteTrackPicture(o.picture, *est, extras); !s.ok()) {
      ctx.Fail(o.json, ExitCode::kFailure, s.error());
      return;
    }
  }
  ctx.Progress(o.json, 1.0, "done");
  ctx.EndProgress(o.json);
  const double compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const estimation::EstimatedPose& fin = est->final_pose;
  const Eigen::Vector3d p = fin.T_map_base.translation();
  const Eigen::Vector3d dr(est->rows.back().dead_reckoning_xy.x(),
                           est->rows.back().dead_reckoning_xy.y(), 0.0);
  const Eigen::Vector3d wo(est->rows.back().wheel_only_xy.x(), est->rows.back().wheel_only_xy.y(),
                           0.0);
  if (o.json) {
    nlohmann::json j = {
        {"input", input},
        {"robot", robot->name},
        {"samples", est->rows.size()},
        {"wheel_samples", streams.wheels.size()},
        {"dropped", {{"imu", dropped_imu}, {"wheels", dropped_wheels}}},
        {"duration_s", est->duration_s},
        {"initial",
         {{"attitude_source", est->initial_attitude_source},
          {"yaw_source", est->initial_yaw_source},
          {"still_s", est->initial_still_s},
          {"rpy_deg",
           {RadToDeg(est->initial_rpy_rad.x()), RadToDeg(est->initial_rpy_rad.y()),
            RadToDeg(est->initial_rpy_rad.z())}},
          {"gyro_bias_radps",
           {est->initial_gyro_bias_radps.x(), est->initial_gyro_bias_radps.y(),
            est->initial_gyro_bias_radps.z()}},
          {"gravity_mps2", est->gravity_used_mps2}}},
        {"gating", GatingJson(*est)},
        {"distance_m", est->stats.distance_m},
        {"final_pose", PoseJson(fin.T_map_base)},
        {"final_yaw_sigma_deg", RadToDeg(fin.yaw_sigma_rad)},
        {"final_position_m",
         {{"estimate", Xy(p)}, {"wheel_speed_gyro_yaw", Xy(dr)}, {"wheel_dead_reckoning", Xy(wo)}}},
        {"compute_s", compute_s}};
    if (!wheel_pose.empty()) j["final_position_m"]["robot_odometry"] = Xy(wheel_pose.back().p_m);
    if (!against_gps.is_null()) j["against_gps"] = against_gps;
    if (!o.out.empty()) j["out"] = o.out;
    if (!o.picture.empty()) j["picture"] = o.picture;
    ctx.EmitJson(j);
    return;
  }
  std::ostream& out = *ctx.out;
  const estimation::Odometry3DStats& s = est->stats;
  const double n = static_cast<double>(std::max<int64_t>(s.imu_samples, 1));
  out << std::fixed << std::setprecision(2);
  out << input << " with " << robot->name << ": " << est->rows.size() << " IMU samples over "
      << est->duration_s << " s, " << streams.wheels.size() << " wheel samples, " << s.distance_m
      << " m driven";
  if (dropped_imu + dropped_wheels > 0) {
    out << " (dropped: " << dropped_imu << " IMU, " << dropped_wheels
        << " wheel messages with a stamp not after the previous one, or not finite)";
  }
  out << "\n";
  out << "initial attitude: " << est->initial_attitude_source << " (still " << est->initial_still_s
      << " s), roll " << RadToDeg(est->initial_rpy_rad.x()) << " pitch "
      << RadToDeg(est->initial_rpy_rad.y()) << " yaw " << RadToDeg(est->initial_rpy_rad.z())
      << " deg (yaw from " << est->initial_yaw_source << "), g " << std::setprecision(4)
      << est->gravity_used_mps2 << std::setprecision(2) << " m/s^2\n";
  out << "gravity: " << s.gravity_applied << " applied ("
      << 100.0 * static_cast<double>(s.gravity_applied) / n << " %), " << s.gravity_gated_norm
      << " gated by | |f| - g |, " << s.gravity_gated_innovation << " by the innovation, "
      << s.gravity_suspended << " suspended in disturbance windows; "
      << est->gravity_gated_windows.size() << " gated runs >= 0.5 s\n";
  out << "disturbance detector (" << estimation::ToString(robot->estimator.disturbance)
      << "): " << s.disturbances << " windows integrated, " << s.disturbances_detected_only
      << " detected only, " << s.disturbance_s << " s held ("
      << 100.0 * s.disturbance_s / std::max(est->duration_s, 1e-9) << " % of the log)";
  if (s.disturbance_saturated) {
    out << "; SATURATED at t = " << s.disturbance_saturated_at_s << " s (held more than "
        << 100.0 * robot->estimator.disturbance_max_fraction
        << " % of the time): it stopped suspending gravity and integrating";
  }
  out << "\n";
  out << "heading (" << estimation::ToString(robot->heading.source) << ", "
      << estimation::ToString(robot->heading.policy) << "): " << est->heading_applied
      << " applied of " << est->heading_readings << " readings (" << est->heading_skipped_rate
      << " over the rate limit, " << est->heading_refused_policy << " refused by the policy)\n";
  out << "stops: " << est->stopped_windows.size() << ", zero-rate updates " << s.zero_rate_applied
      << "; GPS: " << est->gps_readings << " fixes, " << s.position_applied << " applied, "
      << s.position_gated << " gated\n";
  out << std::setprecision(3) << "final position: estimate (" << p.x() << ", " << p.y() << ", "
      << p.z() << ") m; wheel speed + gyro yaw (" << dr.x() << ", " << dr.y()
      << "); (v, w) dead reckoning (" << wo.x() << ", " << wo.y() << ")";
  if (!wheel_pose.empty()) {
    out << "; the robot's odometry (" << wheel_pose.back().p_m.x() << ", "
        << wheel_pose.back().p_m.y() << ")";
  }
  out << "\n";
  if (!gps_text.str().empty()) out << "against the GPS:\n" << gps_text.str();
  if (!o.out.empty()) out << "wrote " << track.size() << " rows to " << o.out << "\n";
  if (!o.picture.empty()) out << "wrote " << o.picture << "\n";
}

nlohmann::json StatsJson(const estimation::Odometry3DStats& s) {
  return {{"imu_samples", s.imu_samples},
          {"wheel_samples", s.wheel_samples},
          {"gravity_applied", s.gravity_applied},
          {"gravity_gated_norm", s.gravity_gated_norm},
          {"gravity_gated_innovation", s.gravity_gated_innovation},
          {"compass_applied", s.compass_applied},
          {"compass_ignored_moving", s.compass_ignored_moving},
          {"compass_ignored_policy", s.compass_ignored_policy},
          {"distance_m", s.distance_m}};
}

void RunEstimate(const EstimateOptions& o, CommandContext& ctx) {
  if (!o.robot.empty() || !o.bag.empty() || !o.archive.empty() || !o.topics.empty() ||
      !o.gps.empty() || !o.picture.empty() || !o.heading.empty() || !o.disturbance.empty()) {
    if (!o.archive.empty() && o.mission < 0) {
      ctx.Fail(o.json, ExitCode::kBadInput, InvalidArgument("--archive needs --mission ID"));
      return;
    }
    if (o.imu.empty() && o.bag.empty() && o.archive.empty()) {
      ctx.Fail(o.json, ExitCode::kBadInput,
               InvalidArgument("give the input: --imu IMU.csv, --bag FILE or --archive A.db "
                               "--mission ID"));
      return;
    }
    RunRobotEstimate(o, ctx);
    return;
  }
  if (o.imu.empty()) {
    ctx.Fail(o.json, ExitCode::kBadInput, InvalidArgument("--imu is required"));
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Result<estimation::CompassPolicy> policy = estimation::ParseCompassPolicy(o.compass);
  if (!policy.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, InvalidArgument("--compass: " + policy.error().message));
    return;
  }
  ctx.Progress(o.json, 0.0, "reading");
  Result<estimation::ImuLog> log = estimation::ReadImuCsv(o.imu);
  if (!log.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, log.error());
    return;
  }
  std::vector<estimation::WheelReading> wheels;
  if (!o.wheels.empty()) {
    Result<std::vector<estimation::WheelReading>> w = estimation::ReadWheelCsv(o.wheels);
    if (!w.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, w.error());
      return;
    }
    wheels = std::move(w).value();
  }
  ctx.Progress(o.json, 0.3, "estimating");
  estimation::LogEstimateOptions options;
  options.odometry.compass_policy = *policy;
  options.initial_yaw_from_reference = o.initial_yaw_from_reference;
  Result<estimation::LogEstimate> est = estimation::EstimateFromLog(*log, wheels, options);
  if (!est.ok()) {
    ctx.Fail(o.json, ExitCodeFor(est.error()), est.error());
    return;
  }
  if (!o.out.empty()) {
    ctx.Progress(o.json, 0.9, "writing");
    if (Status s = estimation::WriteEstimateCsv(o.out, est->rows); !s.ok()) {
      ctx.Fail(o.json, ExitCode::kFailure, s.error());
      return;
    }
  }
  ctx.Progress(o.json, 1.0, "done");
  ctx.EndProgress(o.json);
  const double compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const estimation::EstimatedPose& fin = est->final_pose;
  const double duration_s = log->imu.back().t_s - log->imu.front().t_s;
  if (o.json) {
    nlohmann::json j = {{"imu", o.imu},
                        {"samples", log->imu.size()},
                        {"duration_s", duration_s},
                        {"compass_policy", o.compass},
                        {"initial_yaw_deg", RadToDeg(est->initial_yaw_rad)},
                        {"stats", StatsJson(est->stats)},
                        {"final_pose", PoseJson(fin.T_map_base)},
                        {"final_yaw_sigma_deg", RadToDeg(fin.yaw_sigma_rad)},
                        {"compute_s", compute_s}};
    if (!o.wheels.empty()) j["wheels"] = o.wheels;
    if (!o.out.empty()) j["out"] = o.out;
    if (est->rmse) {
      j["rmse"] = {{"definition", "BROAD (Laidig et al. 2021): q_err = q_est * q_ref^-1"},
                   {"total_deg", est->rmse->total_deg},
                   {"heading_deg", est->rmse->heading_deg},
                   {"inclination_deg", est->rmse->inclination_deg},
                   {"samples", est->rmse->samples_used},
                   {"movement_mask", log->has_movement}};
    }
    ctx.EmitJson(j);
    return;
  }
  std::ostream& out = *ctx.out;
  out << std::fixed << std::setprecision(2);
  out << o.imu << ": " << log->imu.size() << " IMU samples over " << duration_s << " s";
  if (!o.wheels.empty()) out << ", " << wheels.size() << " wheel samples";
  out << "\n";
  const estimation::Odometry3DStats& s = est->stats;
  out << "gravity updates: " << s.gravity_applied << " applied, " << s.gravity_gated_norm
      << " gated (| |a| - g | > " << options.odometry.filter.gravity_gate_mps2 << " m/s^2)\n";
  if (log->has_heading) {
    out << "compass (" << o.compass << "): " << s.compass_applied << " applied, "
        << s.compass_ignored_moving << " ignored while moving\n";
  }
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(fin.T_map_base.linear());
  out << "final attitude: roll " << RadToDeg(rpy.x()) << " pitch " << RadToDeg(rpy.y()) << " yaw "
      << RadToDeg(rpy.z()) << " deg (yaw sigma " << RadToDeg(fin.yaw_sigma_rad) << " deg)\n";
  if (!o.wheels.empty()) {
    const Eigen::Vector3d p = fin.T_map_base.translation();
    const Eigen::Vector3d sp = fin.covariance.block<3, 3>(0, 0).diagonal().cwiseMax(0).cwiseSqrt();
    out << "final position: (" << std::setprecision(3) << p.x() << ", " << p.y() << ", " << p.z()
        << ") m, sigma (" << sp.x() << ", " << sp.y() << ", " << sp.z() << ") m after "
        << std::setprecision(2) << s.distance_m << " m\n";
  }
  if (est->rmse) {
    out << std::setprecision(4) << "RMSE (BROAD definitions, " << est->rmse->samples_used
        << (log->has_movement ? " movement samples" : " samples") << "): total "
        << est->rmse->total_deg << " deg, heading " << est->rmse->heading_deg
        << " deg, inclination " << est->rmse->inclination_deg << " deg\n";
    if (!log->has_heading && !o.initial_yaw_from_reference) {
      out << "  (no heading source: heading and total include the unknown initial yaw; "
             "--initial-yaw-from-reference aligns it)\n";
    }
  }
  if (!o.out.empty()) out << "wrote " << est->rows.size() << " rows to " << o.out << "\n";
}

}  // namespace

void AddEstimateCommands(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<EstimateOptions>();
  auto* cmd = app.add_subcommand(
      "estimate",
      "3D odometry over recorded IMU (and wheel) logs: gravity quaternion Kalman "
      "filter, compass at stops");
  cmd->add_option("--imu", o->imu,
                  "IMU.csv: t_s, gyr_{x,y,z}_radps, acc_{x,y,z}_mps2 [, heading_rad] "
                  "[, ref_qw, ref_qx, ref_qy, ref_qz] [, movement] [, ori_qw, ori_qx, ori_qy, "
                  "ori_qz]");
  cmd->add_option("--wheels", o->wheels, "WHEELS.csv: t_s, v_mps, omega_radps (body frame)");
  auto* compass = cmd->add_option("--compass", o->compass,
                                  "when the heading source is used (with --robot: overrides "
                                  "heading.policy)")
                      ->check(CLI::IsMember({"stopped", "always", "never"}))
                      ->capture_default_str();
  cmd->add_option("--robot", o->robot,
                  "robot file (docs/robots/*.yaml): mounting, noise, heading source, gates")
      ->check(CLI::ExistingFile);
  cmd->add_option("--topic", o->topics, "ROLE=/topic, overriding the robot file (repeatable)");
  cmd->add_option("--bag", o->bag, "read the inputs from a ROS 1 / ROS 2 bag");
  cmd->add_option("--archive", o->archive, "read the inputs from an imported mission of A.db");
  cmd->add_option("--mission", o->mission, "the imported mission's id (with --archive)");
  cmd->add_option("--gps", o->gps,
                  "GPS.csv (t_s, x_m, y_m, z_m in ENU): fused when the robot "
                  "file says gps.fuse, and evaluated against");
  cmd->add_option("--picture", o->picture, "PNG of the track with its gates marked");
  cmd->add_option("--heading", o->heading, "override the robot file's heading.source")
      ->check(CLI::IsMember({"none", "compass", "imu_orientation"}));
  cmd->add_option("--disturbance", o->disturbance,
                  "override the robot file's estimator.disturbance")
      ->check(CLI::IsMember({"off", "detect", "integrate"}));
  cmd->add_option("--out", o->out,
                  "EST.csv: t_s, qw, qx, qy, qz (+ x_m, y_m, z_m with --wheels), one row per "
                  "IMU sample");
  cmd->add_flag("--initial-yaw-from-reference", o->initial_yaw_from_reference,
                "without heading_rad, start from the yaw of the first finite reference");
  cmd->add_flag("--json", o->json, "NDJSON progress events, then the result");
  cmd->callback([o, compass, &ctx] {
    o->compass_given = compass->count() > 0;
    RunEstimate(*o, ctx);
  });
}

}  // namespace terramesh::ground
