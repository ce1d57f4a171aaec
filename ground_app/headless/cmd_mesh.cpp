// `ground_app mesh build`: a scan file -> the terrain mesh of seed §2 (docs/terrain.md).
//   mesh build --scan FILE.ply --out MESH.ply [--cv PCT] [--max-perimeter M]
//              [--decimate-error M] [--no-decimate] [--method raster|cgal|hull]
//              [--decimator schroeder|quadric] [--raster-filter]
//              [--png FILE.png] [--json]
#include <iomanip>
#include <memory>
#include <ostream>

#include "common/io/mesh_io.hpp"
#include "common/io/scan_io.hpp"
#include "common/terrain/mesh_distance.hpp"
#include "common/terrain/mesh_picture.hpp"
#include "common/terrain/pipeline.hpp"
#include "ground_app/headless/commands.hpp"

namespace terramesh::ground {
namespace {

struct MeshBuildOptions {
  std::string scan, out, png, method = "raster";
  std::string decimator;         // empty: the pipeline's default
  double cv_percent = 0.0;       // 0: from the scan's step
  double max_perimeter_m = 0.0;  // 0: default rule
  double decimate_error_m = 0.02;
  bool no_decimate = false;
  bool raster_filter = false;
  bool json = false;
};

nlohmann::json StatsJson(const terrain::SurfaceErrorStats& s) {
  return {{"samples", s.samples}, {"rms_m", s.rms_m}, {"mean_m", s.mean_m}, {"max_m", s.max_m}};
}

void RunMeshBuild(const MeshBuildOptions& o, CommandContext& ctx) {
  terrain::TerrainMeshConfig cfg;
  if (o.method == "raster") {
    cfg.method = terrain::DelaunayMethod::kRasterFlip;
  } else if (o.method == "cgal") {
    cfg.method = terrain::DelaunayMethod::kCgal;
  } else if (o.method == "hull") {
    cfg.method = terrain::DelaunayMethod::kLiftedHull;
  } else {
    ctx.Fail(o.json, ExitCode::kBadInput,
             InvalidArgument("--method must be raster, cgal or hull, got '" + o.method + "'"));
    return;
  }
  if (!o.decimator.empty()) {
    auto d = terrain::ParseDecimationMethod(o.decimator);
    if (!d.ok()) {
      ctx.Fail(
          o.json, ExitCode::kBadInput,
          InvalidArgument("--decimator must be schroeder or quadric, got '" + o.decimator + "'"));
      return;
    }
    cfg.decimator = *d;
  }
  if (o.cv_percent != 0.0) cfg.shadow.cv_threshold_percent = o.cv_percent;
  if (o.max_perimeter_m != 0.0) cfg.shadow.max_perimeter_m = o.max_perimeter_m;
  cfg.shadow.raster_discontinuity = o.raster_filter;
  cfg.decimate = !o.no_decimate;
  cfg.decimation.max_error_m = o.decimate_error_m;
  cfg.keep_full_mesh = true;

  ctx.Progress(o.json, 0.0, "read");
  auto scan = io::ReadScan(o.scan);
  if (!scan.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, scan.error());
    return;
  }
  ctx.Progress(o.json, 0.2, "mesh");
  auto r = terrain::BuildTerrainMesh(*scan, cfg);
  if (!r.ok()) {
    ctx.Fail(o.json, ExitCodeFor(r.error()), r.error());
    return;
  }
  ctx.Progress(o.json, 0.7, "error");
  // Error of the final mesh against the full-resolution filtered mesh, both ways.
  nlohmann::json error = nullptr;
  if (cfg.decimate && !r->full_mesh.faces.empty() && !r->mesh.faces.empty()) {
    auto full = terrain::SurfaceDistance::Build(r->full_mesh);
    auto dec = terrain::SurfaceDistance::Build(r->mesh);
    if (full.ok() && dec.ok()) {
      const auto to_full = terrain::SampledSurfaceError(r->mesh, *full, 3);
      const auto to_dec = terrain::SampledSurfaceError(r->full_mesh, *dec, 1);
      error = {{"bound_m", cfg.decimation.max_error_m},
               {"max_input_vertex_error_m", r->decimation.max_vertex_error_m},
               {"decimated_to_full", StatsJson(to_full)},
               {"full_vertices_to_decimated", StatsJson(to_dec)}};
    }
  }
  ctx.Progress(o.json, 0.85, "write");
  if (Status s = io::WriteMesh(o.out, r->mesh); !s.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, s.error());
    return;
  }
  if (!o.png.empty()) {
    terrain::MeshPictureOptions po;
    po.title = "mesh build: " + std::to_string(r->decimated_triangles) + " triangles (red: " +
               std::to_string(r->removed_cv + r->removed_perimeter + r->removed_discontinuity) +
               " shadow triangles)";
    std::vector<Face> shadows = r->removed_cv_faces;
    shadows.insert(shadows.end(), r->removed_perimeter_faces.begin(),
                   r->removed_perimeter_faces.end());
    shadows.insert(shadows.end(), r->removed_discontinuity_faces.begin(),
                   r->removed_discontinuity_faces.end());
    // The final mesh has its own vertex numbering: draw it with the removed faces of the full
    // mesh over the full mesh's vertices.
    TriangleMesh picture = r->mesh;
    const auto base = static_cast<int32_t>(picture.vertices.size());
    picture.vertices.insert(picture.vertices.end(), r->full_mesh.vertices.begin(),
                            r->full_mesh.vertices.end());
    for (Face& f : shadows) {
      for (int32_t& v : f) v += base;
    }
    const Pose3 T = cfg.map_frame ? scan->T_map_scanner_estimated : Pose3::Identity();
    if (Status s = terrain::WriteMeshPicture(o.png, picture, shadows, T, po); !s.ok()) {
      ctx.Fail(o.json, ExitCode::kFailure, s.error());
      return;
    }
  }
  ctx.EndProgress(o.json);
  const auto& t = r->times;
  if (o.json) {
    ctx.EmitJson({{"scan", o.scan},
                  {"out", o.out},
                  {"png", o.png.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.png)},
                  {"method", terrain::ToString(cfg.method)},
                  {"decimator", cfg.decimate ? nlohmann::json(std::string(
                                                   terrain::DecimationMethodName(cfg.decimator)))
                                             : nlohmann::json(nullptr)},
                  {"points", r->points},
                  {"delaunay_triangles", r->delaunay_triangles},
                  {"removed_cv", r->removed_cv},
                  {"removed_perimeter", r->removed_perimeter},
                  {"raster_filter", cfg.shadow.raster_discontinuity},
                  {"removed_discontinuity", r->removed_discontinuity},
                  {"filtered_triangles", r->filtered_triangles},
                  {"decimated_triangles", r->decimated_triangles},
                  {"cv_threshold_percent", r->thresholds.cv_percent},
                  {"max_perimeter_m", r->thresholds.max_perimeter_m},
                  {"lawson_flips", r->triangulation_stats.flips},
                  {"fell_back_to_cgal", r->triangulation_stats.fell_back_to_cgal},
                  {"error", error},
                  {"times_s",
                   {{"delaunay", t.delaunay_s},
                    {"shadow_filter", t.shadow_filter_s},
                    {"decimation", t.decimation_s},
                    {"total", t.total_s}}}});
    return;
  }
  *ctx.out << std::fixed << std::setprecision(1) << o.scan << ": " << r->points << " points -> "
           << r->delaunay_triangles << " Delaunay triangles (" << terrain::ToString(cfg.method)
           << ", " << 1e3 * t.delaunay_s << " ms)\n"
           << "shadow filter: " << r->removed_cv << " removed by CV > " << r->thresholds.cv_percent
           << " %, " << r->removed_perimeter << " by perimeter > " << r->thresholds.max_perimeter_m
           << " m, " << r->removed_discontinuity << " by the raster discontinuity test -> "
           << r->filtered_triangles << " triangles (" << std::setprecision(2)
           << 1e3 * t.shadow_filter_s << " ms)\n";
  if (cfg.decimate) {
    *ctx.out << std::setprecision(1) << "decimation ("
             << terrain::DecimationMethodName(cfg.decimator) << ", bound "
             << 1e3 * cfg.decimation.max_error_m << " mm): " << r->decimated_triangles
             << " triangles ("
             << 100.0 * static_cast<double>(r->decimated_triangles) /
                    static_cast<double>(std::max<int64_t>(1, r->filtered_triangles))
             << " %), " << 1e3 * t.decimation_s << " ms\n";
    if (!error.is_null()) {
      *ctx.out << std::setprecision(2) << "error vs the full mesh: RMS "
               << 1e3 * error["decimated_to_full"]["rms_m"].get<double>() << " mm, max "
               << 1e3 * error["decimated_to_full"]["max_m"].get<double>()
               << " mm; input vertices within " << 1e3 * r->decimation.max_vertex_error_m
               << " mm\n";
    }
  }
  *ctx.out << "wrote " << o.out << (o.png.empty() ? "" : " and " + o.png) << "\n";
}

}  // namespace

void AddMeshCommands(CLI::App& app, CommandContext& ctx) {
  auto* group = app.add_subcommand("mesh", "terrain meshes from scans (seed §2)");
  group->require_subcommand(1);
  auto o = std::make_shared<MeshBuildOptions>();
  auto* cmd = group->add_subcommand(
      "build", "scan -> Delaunay mesh -> shadow filter -> decimation, written as a PLY mesh");
  cmd->add_option("--scan", o->scan, "input scan (.ply or .xyz)")->required();
  cmd->add_option("--out", o->out, "output mesh (.ply or .obj)")->required();
  cmd->add_option("--cv", o->cv_percent,
                  "CV threshold in percent (default: from the scan's step, 8 % at 0.26°, 4 % at "
                  "0.16°)");
  cmd->add_option("--max-perimeter", o->max_perimeter_m,
                  "perimeter threshold in metres (default: a quarter of the largest range)");
  cmd->add_option("--decimate-error", o->decimate_error_m,
                  "decimation bound in metres: input vertices stay this close to the result")
      ->capture_default_str();
  cmd->add_flag("--no-decimate", o->no_decimate, "stop after the shadow filter");
  cmd->add_flag("--raster-filter", o->raster_filter,
                "add the raster discontinuity test to the paper's shadow filters (removes the "
                "small-gap shadows near the scanner, and grazing ground farther out)");
  cmd->add_option("--decimator", o->decimator,
                  "decimation: schroeder (the paper's vertex decimation, the default) or quadric "
                  "(edge collapse: fewer triangles at the same bound, slower)");
  cmd->add_option("--method", o->method, "Delaunay method: raster (default), cgal or hull");
  cmd->add_option("--png", o->png, "write a picture of the mesh (shadow triangles in red)");
  cmd->add_flag("--json", o->json, "NDJSON progress events, then the result");
  cmd->callback([o, &ctx] { RunMeshBuild(*o, ctx); });
}

}  // namespace terramesh::ground
