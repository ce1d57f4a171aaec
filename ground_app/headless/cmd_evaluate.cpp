// `ground_app evaluate`: an estimated track against a reference (docs/estimation.md §8).
//   evaluate --estimate EST.csv (--reference REF.csv | --bag FILE [--robot R] [--topic gps=/fix])
//            [--rpe 10,100] [--picture PNG] [--json]
// EST.csv and REF.csv: t_s, x_m, y_m, z_m [, qw, qx, qy, qz] (columns by name). With --bag the
// reference is the bag's GPS in local ENU, on the clock of `archive export log` / `estimate`
// (seconds from the first IMU stamp).
#include <chrono>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "common/estimation/robot_log_streams.hpp"
#include "common/estimation/trajectory_eval.hpp"
#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/robot_inputs.hpp"

namespace terramesh::ground {
namespace {

struct EvaluateOptions {
  std::string estimate;
  std::string reference;
  std::string bag;
  std::string robot;
  std::vector<std::string> topics;
  std::vector<double> rpe = {10.0, 100.0};
  std::string picture;
  bool json = false;
};

void RunEvaluate(const EvaluateOptions& o, CommandContext& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.reference.empty() == o.bag.empty()) {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument("give exactly one reference: --reference REF.csv or --bag FILE"));
    return;
  }
  for (double d : o.rpe) {
    if (!(d > 0.0) || !std::isfinite(d)) {
      ctx.Fail(o.json, ExitCode::kBadInput,
               InvalidArgument("--rpe: distances must be > 0 m, got " + std::to_string(d)));
      return;
    }
  }
  auto est = estimation::ReadTrackCsv(o.estimate);
  if (!est.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, est.error());
    return;
  }
  std::vector<estimation::TrackPoint> ref;
  if (!o.reference.empty()) {
    auto r = estimation::ReadTrackCsv(o.reference);
    if (!r.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, r.error());
      return;
    }
    ref = std::move(r).value();
  } else {
    auto robot = LoadRobot(o.robot, o.topics);
    if (!robot.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, robot.error());
      return;
    }
    auto log = ReadBagForRobot(o.bag, *robot);
    if (!log.ok()) {
      ctx.Fail(o.json, ExitCodeFor(log.error()), log.error());
      return;
    }
    auto ls = estimation::StreamsFromLog(*log, *robot);
    if (!ls.ok()) {
      ctx.Fail(o.json, ExitCode::kBadInput, ls.error());
      return;
    }
    if (ls->gps_track.empty()) {
      ctx.Fail(o.json, ExitCode::kBadInput,
               InvalidArgument(o.bag + ": no GPS fix with status >= 0 (topics.gps of the robot "
                                       "file, or --topic gps=/name)"));
      return;
    }
    ref = std::move(ls->gps_track);
  }
  estimation::EvaluationOptions options;
  options.rpe_distances_m = o.rpe;
  auto ev = estimation::EvaluateTrajectory(*est, ref, options);
  if (!ev.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument(o.estimate + " against the reference: " + ev.error().message));
    return;
  }
  if (!o.picture.empty()) {
    std::ostringstream t;
    t << std::fixed << std::setprecision(2) << "ATE 2-D " << ev->ate_2d.rmse_m << " m over "
      << std::setprecision(1) << ev->distance_m << " m (" << std::setprecision(2)
      << 100.0 * ev->ate_2d.rmse_m / std::max(ev->distance_m, 1e-9) << " %)";
    if (Status s = WriteEvaluationPicture(o.picture, *ev, t.str()); !s.ok()) {
      ctx.Fail(o.json, ExitCode::kFailure, s.error());
      return;
    }
  }
  const double compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto ate = [](const estimation::AteStats& a) {
    return nlohmann::json{
        {"rmse_m", a.rmse_m},
        {"mean_m", a.mean_m},
        {"median_m", a.median_m},
        {"max_m", a.max_m},
        {"alignment_yaw_deg", RadToDeg(a.alignment.yaw_rad)},
        {"alignment_t_m", {a.alignment.t.x(), a.alignment.t.y(), a.alignment.t.z()}}};
  };
  if (o.json) {
    nlohmann::json rpe = nlohmann::json::array();
    for (const auto& r : ev->rpe) {
      rpe.push_back({{"distance_m", r.distance_m},
                     {"pairs", r.pairs},
                     {"rmse_m", r.rmse_m},
                     {"mean_m", r.mean_m},
                     {"max_m", r.max_m},
                     {"rmse_percent", r.rmse_percent}});
    }
    ctx.EmitJson(
        {{"estimate", o.estimate},
         {"reference", o.reference.empty() ? o.bag + " (GPS)" : o.reference},
         {"reference_points", ev->reference_points},
         {"matched", ev->matched},
         {"duration_s", ev->duration_s},
         {"distance_m", ev->distance_m},
         {"ate_2d", ate(ev->ate_2d)},
         {"ate_3d", ate(ev->ate_3d)},
         {"ate_2d_percent_of_distance", 100.0 * ev->ate_2d.rmse_m / std::max(ev->distance_m, 1e-9)},
         {"rpe", rpe},
         {"final_error_m", ev->final_error_m},
         {"final_error_percent", ev->final_error_percent},
         {"heading",
          {{"reference", ev->heading_reference},
           {"samples", ev->heading_samples},
           {"rmse_deg", ev->heading_rmse_deg},
           {"max_deg", ev->heading_max_deg}}},
         {"compute_s", compute_s}});
    return;
  }
  std::ostream& out = *ctx.out;
  out << std::fixed << std::setprecision(3);
  out << o.estimate << ": " << ev->matched << " of " << ev->reference_points
      << " reference points matched over " << ev->duration_s << " s, " << ev->distance_m
      << " m of reference path\n";
  out << "ATE after 2-D alignment: RMSE " << ev->ate_2d.rmse_m << " m ("
      << 100.0 * ev->ate_2d.rmse_m / std::max(ev->distance_m, 1e-9) << " % of the distance), mean "
      << ev->ate_2d.mean_m << ", median " << ev->ate_2d.median_m << ", max " << ev->ate_2d.max_m
      << " m\n";
  out << "ATE after 3-D alignment: RMSE " << ev->ate_3d.rmse_m << " m, max " << ev->ate_3d.max_m
      << " m\n";
  for (const auto& r : ev->rpe) {
    out << "RPE per " << r.distance_m << " m: ";
    if (r.pairs == 0) {
      out << "the track is shorter\n";
    } else {
      out << r.rmse_m << " m RMS (" << r.rmse_percent << " %), max " << r.max_m << " m over "
          << r.pairs << " pairs\n";
    }
  }
  out << "final error: " << ev->final_error_m << " m (" << ev->final_error_percent
      << " % of the distance)\n";
  out << "heading error (" << ev->heading_reference << "): " << ev->heading_rmse_deg
      << " deg RMS, max " << ev->heading_max_deg << " deg over " << ev->heading_samples
      << " samples\n";
  if (!o.picture.empty()) out << "wrote " << o.picture << "\n";
}

}  // namespace

void AddEvaluateCommands(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<EvaluateOptions>();
  auto* cmd = app.add_subcommand(
      "evaluate",
      "an estimated track against a reference: ATE after 2-D and 3-D rigid alignment, RPE per "
      "distance, final error, heading error");
  cmd->add_option("--estimate", o->estimate, "EST.csv: t_s, x_m, y_m, z_m [, qw, qx, qy, qz]")
      ->required();
  cmd->add_option("--reference", o->reference, "REF.csv, the same columns");
  cmd->add_option("--bag", o->bag, "a bag whose GPS (NavSatFix) is the reference");
  cmd->add_option("--robot", o->robot, "robot file for --bag (its topics)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--topic", o->topics, "ROLE=/topic for --bag (repeatable)");
  cmd->add_option("--rpe", o->rpe, "RPE distances, m")->delimiter(',')->capture_default_str();
  cmd->add_option("--picture", o->picture, "PNG of both tracks after the 2-D alignment");
  cmd->add_flag("--json", o->json, "the result as JSON");
  cmd->callback([o, &ctx] { RunEvaluate(*o, ctx); });
}

}  // namespace terramesh::ground
