// `ground_app reproduce terrain`: the paper's terrain-modelling experiment in simulation
// (seed §2, Figures 5 and 6; docs/results/terrain.md).
//   reproduce terrain [--out DIR] [--step DEG] [--pose x,y,yaw] [--seed N]
//                     [--decimate-error M] [--json]
// Simulates a scan of about 49,500 returns of the default world, runs the pipeline, scores the
// shadow filter against the simulator's ground truth, measures the decimated mesh against the
// full mesh and the true surface, and writes the pictures beside a markdown summary.
#include <chrono>
#include <fstream>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/mesh_distance.hpp"
#include "common/terrain/mesh_picture.hpp"
#include "common/terrain/pipeline.hpp"
#include "common/terrain/shadow_truth.hpp"
#include "ground_app/headless/commands.hpp"

namespace terramesh::ground {
namespace {

struct ReproduceTerrainOptions {
  std::string out = "reproduce_terrain";
  double step_deg = 0.177;  // ~49.5k returns from the default pose (the paper: 49,468)
  std::string pose = "20,60,0";
  uint64_t seed = 1;
  double decimate_error_m = 0.02;
  bool raster_filter = false;  // add the raster discontinuity test to the paper's filters
  bool json = false;
};

// The paper's figures (seed §2.2-2.3, Figures 5 and 6).
constexpr int64_t kPaperPoints = 49468;
constexpr int64_t kPaperShadow = 1279;
constexpr int64_t kPaperFiltered = 97623;
constexpr int64_t kPaperDecimated = 23775;

std::string Fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void RunReproduceTerrain(const ReproduceTerrainOptions& o, CommandContext& ctx) {
  const auto t_start = std::chrono::steady_clock::now();
  auto pose = ParsePose2D(o.pose, "--pose");
  if (!pose.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, pose.error());
    return;
  }
  if (!(o.step_deg > 0.0)) {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument("--step must be > 0 degrees, got " + Fmt(o.step_deg, 3)));
    return;
  }
  ctx.Progress(o.json, 0.0, "world");
  sim::WorldConfig wc;
  wc.seed = o.seed;
  auto world = sim::GenerateWorld(wc);
  if (!world.ok()) {
    ctx.Fail(o.json, ExitCodeFor(world.error()), world.error());
    return;
  }
  sim::LidarConfig lc;
  lc.azimuth_step_rad = lc.elevation_step_rad = DegToRad(o.step_deg);
  auto lidar = sim::LidarSimulator::Create(*world, lc);
  if (!lidar.ok()) {
    ctx.Fail(o.json, ExitCodeFor(lidar.error()), lidar.error());
    return;
  }
  const auto& xyyaw = *pose;
  auto base = sim::RoverPoseOnGround(*world, xyyaw[0], xyyaw[1], DegToRad(xyyaw[2]));
  if (!base.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, base.error());
    return;
  }
  ctx.Progress(o.json, 0.1, "scan");
  auto scan = lidar->AcquireFromBase(*base, o.seed);
  if (!scan.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, scan.error());
    return;
  }
  scan->id = 1;
  ctx.Progress(o.json, 0.3, "mesh");
  terrain::TerrainMeshConfig cfg;
  cfg.keep_full_mesh = true;
  cfg.decimation.max_error_m = o.decimate_error_m;
  cfg.shadow.raster_discontinuity = o.raster_filter;
  auto r = terrain::BuildTerrainMesh(*scan, cfg);
  if (!r.ok()) {
    ctx.Fail(o.json, ExitCodeFor(r.error()), r.error());
    return;
  }

  // Shadow filter against the simulator's truth, on the Delaunay triangles.
  ctx.Progress(o.json, 0.5, "shadow truth");
  auto tri = terrain::TriangulateScan(*scan);
  std::vector<double> range(scan->size());
  for (size_t i = 0; i < scan->size(); ++i) range[i] = scan->points_scanner[i].norm();
  // The paper's filters alone (CV, perimeter) and the default (with the raster discontinuity
  // test), each against both truths (docs/terrain.md §Shadow ground truth).
  const std::vector<uint8_t> paper =
      terrain::ClassifyShadows(scan->points_scanner, range, tri->faces, r->thresholds);
  const std::vector<uint8_t> disc =
      terrain::RasterDiscontinuities(range, scan->row, scan->col, scan->grid, cfg.shadow.raster);
  const std::vector<uint8_t> ours = terrain::ClassifyShadows(
      scan->points_scanner, range, scan->row, scan->col, disc, tri->faces, r->thresholds);
  const sim::RayCaster& rc = lidar->ray_caster();
  const terrain::RangeCaster cast = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& d) {
    auto hit = rc.Cast(origin, d, lc.min_range_m, lc.max_range_m);
    return hit ? std::optional<double>(hit->distance_m) : std::nullopt;
  };
  nlohmann::json shadow_scores = nlohmann::json::array();
  std::ostringstream score_md;
  const std::vector<uint8_t> truth_jump = terrain::TrueShadowFaces(*scan, tri->faces, cast);
  const std::vector<uint8_t> truth_interior =
      terrain::TrueShadowFacesInterior(*scan, tri->faces, cast);
  for (const auto& [truth_name, truth] : {std::pair{"interior off the surface", &truth_interior},
                                          std::pair{"range jump > 10 %", &truth_jump}}) {
    for (const auto& [filter_name, removed] : {std::pair{"paper (CV + perimeter)", &paper},
                                               std::pair{"paper + raster discontinuity", &ours}}) {
      const terrain::ShadowScore s = terrain::ScoreShadows(*truth, *removed);
      shadow_scores.push_back({{"truth", truth_name},
                               {"filter", filter_name},
                               {"true_positive", s.true_positive},
                               {"false_positive", s.false_positive},
                               {"false_negative", s.false_negative},
                               {"precision", s.precision},
                               {"recall", s.recall}});
      score_md << "| " << truth_name << " | " << filter_name << " | " << s.true_positive << " | "
               << s.false_positive << " | " << s.false_negative << " | " << Fmt(s.precision, 3)
               << " | " << Fmt(s.recall, 3) << " |\n";
    }
  }

  // Decimation error against the full mesh and the true surface (within 20 m of the scanner).
  ctx.Progress(o.json, 0.7, "error");
  const Eigen::Vector3d eye = scan->T_map_scanner_true->translation();
  auto near = [&](const Eigen::Vector3d& p) { return (p - eye).norm() <= 20.0; };
  auto world_d = terrain::SurfaceDistance::Build(world->mesh);
  auto full_d = terrain::SurfaceDistance::Build(r->full_mesh);
  if (!world_d.ok() || !full_d.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, world_d.ok() ? full_d.error() : world_d.error());
    return;
  }
  const auto dec_full = terrain::SampledSurfaceError(r->mesh, *full_d, 3);
  const auto dec_truth = terrain::SampledSurfaceError(r->mesh, *world_d, 3, near);
  const auto full_truth = terrain::SampledSurfaceError(r->full_mesh, *world_d, 3, near);

  ctx.Progress(o.json, 0.85, "pictures");
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  const std::filesystem::path dir(o.out);
  std::vector<Face> shadows = r->removed_cv_faces;
  shadows.insert(shadows.end(), r->removed_perimeter_faces.begin(),
                 r->removed_perimeter_faces.end());
  shadows.insert(shadows.end(), r->removed_discontinuity_faces.begin(),
                 r->removed_discontinuity_faces.end());
  const int64_t removed_all = r->removed_cv + r->removed_perimeter + r->removed_discontinuity;
  terrain::MeshPictureOptions po;
  po.title = "Delaunay mesh of " + std::to_string(r->points) + " points, " +
             std::to_string(removed_all) + " shadow triangles (red), " +
             std::to_string(r->filtered_triangles) + " left";
  po.wireframe = false;
  const Pose3 T = scan->T_map_scanner_estimated;
  Status s1 =
      terrain::WriteMeshPicture(dir / "terrain_fig5_mesh.png", r->full_mesh, shadows, T, po);
  po.title = "Decimated: " + std::to_string(r->decimated_triangles) + " triangles";
  po.wireframe = true;
  Status s2 = terrain::WriteMeshPicture(dir / "terrain_fig6_decimated.png", r->mesh, {}, T, po);
  if (!s1.ok() || !s2.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, s1.ok() ? s2.error() : s1.error());
    return;
  }
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::ostringstream md;
  md << "| quantity | paper (seed §2, Fig. 5-6) | ours |\n|---|---|---|\n"
     << "| points | " << kPaperPoints << " | " << r->points << " |\n"
     << "| Delaunay triangles | " << kPaperFiltered + kPaperShadow << " | " << r->delaunay_triangles
     << " |\n"
     << "| shadow triangles removed | " << kPaperShadow << " | " << removed_all << " (CV "
     << r->removed_cv << ", perimeter " << r->removed_perimeter << ", raster discontinuity "
     << r->removed_discontinuity << ") |\n"
     << "| triangles after filtering | " << kPaperFiltered << " | " << r->filtered_triangles
     << " |\n"
     << "| after decimation | " << kPaperDecimated << " ("
     << Fmt(100.0 * kPaperDecimated / kPaperFiltered, 1) << " %) | " << r->decimated_triangles
     << " ("
     << Fmt(100.0 * static_cast<double>(r->decimated_triangles) /
                static_cast<double>(r->filtered_triangles),
            1)
     << " %) |\n\n"
     << "Scan: default world (seed " << o.seed << "), rover at (" << o.pose << "), "
     << Fmt(o.step_deg, 3) << "° steps, CV threshold " << Fmt(r->thresholds.cv_percent, 2)
     << " %, perimeter threshold " << Fmt(r->thresholds.max_perimeter_m, 1)
     << " m, decimation bound " << Fmt(1e3 * o.decimate_error_m, 0) << " mm, shadow filters: "
     << (o.raster_filter ? "the paper's + raster discontinuity (--raster-filter)"
                         : "the paper's (CV, perimeter)")
     << ".\n\n"
     << "Shadow filters against the simulator's truths (docs/terrain.md §Shadow ground truth: "
        "interior rays off the true surface by more than 5 sigma + 1/4 of the triangle's range "
        "spread, or the true range jumping inside the triangle by > 10 % of its range):\n\n"
     << "| truth | filter | TP | FP | FN | precision | recall |\n"
        "|---|---|---|---|---|---|---|\n"
     << score_md.str() << "\n"
     << "Decimated mesh: RMS " << Fmt(1e3 * dec_full.rms_m, 2) << " mm, max "
     << Fmt(1e3 * dec_full.max_m, 1) << " mm from the full mesh; within 20 m of the scanner, "
     << "RMS " << Fmt(1e3 * dec_truth.rms_m, 2) << " mm, max " << Fmt(1e3 * dec_truth.max_m, 1)
     << " mm from the true surface (full mesh: RMS " << Fmt(1e3 * full_truth.rms_m, 2)
     << " mm, max " << Fmt(1e3 * full_truth.max_m, 1) << " mm).\n\n"
     << "Times: Delaunay " << Fmt(1e3 * r->times.delaunay_s, 1) << " ms, shadow filter "
     << Fmt(1e3 * r->times.shadow_filter_s, 2) << " ms, decimation "
     << Fmt(1e3 * r->times.decimation_s, 1) << " ms.\n";
  {
    std::ofstream f(dir / "terrain_results.md");
    f << "# Terrain reproduction (ground_app reproduce terrain)\n\n"
      << md.str() << "\n![Fig. 5](terrain_fig5_mesh.png)\n![Fig. 6](terrain_fig6_decimated.png)\n";
    if (!f) {
      ctx.Fail(o.json, ExitCode::kFailure,
               Internal("cannot write " + (dir / "terrain_results.md").string()));
      return;
    }
  }
  ctx.EndProgress(o.json);
  auto stats = [](const terrain::SurfaceErrorStats& s) {
    return nlohmann::json{{"samples", s.samples}, {"rms_m", s.rms_m}, {"max_m", s.max_m}};
  };
  if (o.json) {
    ctx.EmitJson({{"paper",
                   {{"points", kPaperPoints},
                    {"shadow_removed", kPaperShadow},
                    {"filtered_triangles", kPaperFiltered},
                    {"decimated_triangles", kPaperDecimated}}},
                  {"ours",
                   {{"points", r->points},
                    {"delaunay_triangles", r->delaunay_triangles},
                    {"removed_cv", r->removed_cv},
                    {"removed_perimeter", r->removed_perimeter},
                    {"removed_discontinuity", r->removed_discontinuity},
                    {"filtered_triangles", r->filtered_triangles},
                    {"decimated_triangles", r->decimated_triangles}}},
                  {"raster_filter", o.raster_filter},
                  {"cv_threshold_percent", r->thresholds.cv_percent},
                  {"max_perimeter_m", r->thresholds.max_perimeter_m},
                  {"shadow_scores", shadow_scores},
                  {"decimated_to_full", stats(dec_full)},
                  {"decimated_to_truth_20m", stats(dec_truth)},
                  {"full_to_truth_20m", stats(full_truth)},
                  {"times_s",
                   {{"delaunay", r->times.delaunay_s},
                    {"shadow_filter", r->times.shadow_filter_s},
                    {"decimation", r->times.decimation_s},
                    {"total", total_s}}},
                  {"out", o.out}});
    return;
  }
  *ctx.out << md.str() << "\nwrote " << (dir / "terrain_results.md").string()
           << " and two pictures (" << Fmt(total_s, 1) << " s)\n";
}

// The `reproduce` group is shared by every experiment file: found or created here.
CLI::App* ReproduceGroup(CLI::App& app) {
  const std::vector<CLI::App*> found =
      app.get_subcommands([](CLI::App* a) { return a->get_name() == "reproduce"; });
  if (!found.empty()) return found.front();
  CLI::App* group =
      app.add_subcommand("reproduce", "reproduce the paper's experiments in simulation");
  group->require_subcommand(1);
  return group;
}

}  // namespace

void AddReproduceTerrainCommands(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ReproduceTerrainOptions>();
  auto* cmd = ReproduceGroup(app)->add_subcommand(
      "terrain", "seed §2: scan -> Delaunay mesh -> shadow filter -> decimation, Figures 5-6");
  cmd->add_option("--out", o->out, "folder for the pictures and terrain_results.md")
      ->capture_default_str();
  cmd->add_option("--step", o->step_deg, "LIDAR angular step in degrees")->capture_default_str();
  cmd->add_option("--pose", o->pose, "rover pose x,y,yaw (m, m, deg)")->capture_default_str();
  cmd->add_option("--seed", o->seed, "world and scan seed")->capture_default_str();
  cmd->add_option("--decimate-error", o->decimate_error_m, "decimation bound in metres")
      ->capture_default_str();
  cmd->add_flag("--raster-filter", o->raster_filter,
                "add the raster discontinuity test to the paper's shadow filters");
  cmd->add_flag("--json", o->json, "NDJSON progress events, then the result");
  cmd->callback([o, &ctx] { RunReproduceTerrain(*o, ctx); });
}

}  // namespace terramesh::ground
