// `ground_app plan`: path planning on a mesh or a DEM (seed §4; docs/planning.md).
//   plan --mesh FILE.ply|--dem FILE.tif --from X,Y[,Z] --to X,Y[,Z] [--cost NAME[:k=v,...]]
//        [--algorithm dijkstra|astar|astar_alt|boost_dijkstra|boost_astar] [--segment-min M]
//        [--segment-max M] [--no-simplify] [--dem-mode grid|rtin] [--dem-error M] [--png FILE]
//        [--json]
//   plan --list-costs [--json]       the cost-function registry (ListCostFunctions)
// JSON: the waypoints before and after simplification, the segments (length, cost, max slope,
// end pose), length, cost, max slope, nodes expanded, and the time of each stage.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>

#include "common/io/dem_io.hpp"
#include "common/io/mesh_io.hpp"
#include "common/planning/plan_picture.hpp"
#include "common/planning/planner.hpp"
#include "common/terrain/dem_mesh.hpp"
#include "ground_app/headless/commands.hpp"

namespace terramesh::ground {

// Shared with cmd_reproduce_planning.cpp (declared there).
nlohmann::json PlanJson(const planning::PlanResult& plan);
Status WritePlanPng(const std::filesystem::path& png, planning::CostModel& model,
                    const planning::PlanResult& plan, const std::string& title, int size_px = 1200,
                    int quantize = 1);
terrain::DemRaster DemRasterFromIo(const io::Dem& dem);

namespace {

struct PlanOptions {
  std::string mesh, dem;
  std::string from, to;
  std::string cost = "distance_slope";
  std::string algorithm = "astar_bidir";
  std::string direction = "auto";
  double segment_min_m = 20.0, segment_max_m = 30.0;
  bool no_simplify = false;
  std::string dem_mode = "grid";
  double dem_error_m = 0.05;
  std::string png;
  bool list_costs = false;
  bool json = false;
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json Xyz(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// "x,y" or "x,y,z" in metres.
Result<std::array<double, 3>> ParsePoint(const std::string& text, const std::string& flag,
                                         bool* has_z) {
  std::array<double, 3> v{0, 0, 0};
  std::stringstream in(text);
  std::string part;
  int n = 0;
  while (std::getline(in, part, ',')) {
    if (n == 3) return InvalidArgument(flag + ": '" + text + "' has more than 3 coordinates");
    char* end = nullptr;
    v[static_cast<size_t>(n)] = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() ||
        !std::isfinite(v[static_cast<size_t>(n)])) {
      return InvalidArgument(flag + ": '" + part + "' in '" + text + "' is not a finite number");
    }
    ++n;
  }
  if (n < 2) return InvalidArgument(flag + ": '" + text + "' is not x,y or x,y,z (m)");
  *has_z = n == 3;
  return v;
}

void ListCosts(const PlanOptions& o, CommandContext& ctx) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : planning::ListCostFunctions()) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& p : f.parameters) {
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"default", p.default_value},
                        {"min", p.min_value},
                        {"max", p.max_value},
                        {"description", p.description}});
    }
    list.push_back({{"name", f.name}, {"description", f.description}, {"parameters", params}});
  }
  if (o.json) {
    ctx.EmitJson({{"cost_functions", list}});
    return;
  }
  for (const auto& f : planning::ListCostFunctions()) {
    *ctx.out << f.name << ": " << f.description << "\n";
    for (const auto& p : f.parameters) {
      *ctx.out << "    " << p.name << " [" << p.min_value << ", " << p.max_value << "] " << p.unit
               << ", default " << p.default_value << ": " << p.description << "\n";
    }
  }
}

void RunPlan(const PlanOptions& o, CommandContext& ctx) {
  if (o.list_costs) {
    ListCosts(o, ctx);
    return;
  }
  if (o.mesh.empty() == o.dem.empty()) {
    ctx.Fail(o.json, ExitCode::kBadInput, InvalidArgument("plan: give one of --mesh or --dem"));
    return;
  }
  if (o.from.empty() || o.to.empty()) {
    ctx.Fail(o.json, ExitCode::kBadInput, InvalidArgument("plan: --from and --to are required"));
    return;
  }
  bool from_z = false, to_z = false;
  auto from = ParsePoint(o.from, "--from", &from_z);
  auto to = ParsePoint(o.to, "--to", &to_z);
  auto profile = planning::ParseCostProfile(o.cost);
  auto algo = planning::ParseSearchAlgorithm(o.algorithm);
  auto direction = planning::ParseSearchDirection(o.direction);
  for (const Error* e :
       {from.ok() ? nullptr : &from.error(), to.ok() ? nullptr : &to.error(),
        profile.ok() ? nullptr : &profile.error(), algo.ok() ? nullptr : &algo.error(),
        direction.ok() ? nullptr : &direction.error()}) {
    if (e != nullptr) {
      ctx.Fail(o.json, ExitCode::kBadInput, *e);
      return;
    }
  }
  const auto t_load = std::chrono::steady_clock::now();
  TriangleMesh mesh;
  std::string source;
  if (!o.mesh.empty()) {
    auto m = io::ReadMesh(o.mesh);
    if (!m.ok()) {
      ctx.Fail(o.json, ExitCodeFor(m.error()), m.error());
      return;
    }
    mesh = std::move(*m);
    source = o.mesh;
  } else {
    if (o.dem_mode != "grid" && o.dem_mode != "rtin") {
      ctx.Fail(o.json, ExitCode::kBadInput,
               InvalidArgument("--dem-mode '" + o.dem_mode + "': use grid or rtin"));
      return;
    }
    auto dem = io::ReadDem(o.dem);
    if (!dem.ok()) {
      ctx.Fail(o.json, ExitCodeFor(dem.error()), dem.error());
      return;
    }
    terrain::DemMeshConfig cfg;
    cfg.mode = o.dem_mode == "rtin" ? terrain::DemMeshMode::kRtin : terrain::DemMeshMode::kFullGrid;
    cfg.max_error_m = o.dem_error_m;
    auto m = terrain::DemToMesh(DemRasterFromIo(*dem), cfg);
    if (!m.ok()) {
      ctx.Fail(o.json, ExitCodeFor(m.error()), m.error());
      return;
    }
    mesh = std::move(*m);
    source = o.dem;
  }
  const double load_s = Seconds(t_load);
  if (o.json) ctx.Progress(true, 0.3, "graph");
  const auto t_graph = std::chrono::steady_clock::now();
  auto planner = planning::Planner::Create(std::move(mesh));
  if (!planner.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, planner.error());
    return;
  }
  const double graph_s = Seconds(t_graph);
  planning::PlanRequest req;
  req.start_x_m = (*from)[0], req.start_y_m = (*from)[1];
  if (from_z) req.start_z_m = (*from)[2];
  req.goal_x_m = (*to)[0], req.goal_y_m = (*to)[1];
  if (to_z) req.goal_z_m = (*to)[2];
  req.algorithm = *algo;
  req.direction = *direction;
  req.simplify = !o.no_simplify;
  req.segments = {o.segment_min_m, o.segment_max_m};
  if (o.json) ctx.Progress(true, 0.5, "plan");
  auto plan = planner->Plan(*profile, req);
  if (!plan.ok()) {
    ctx.Fail(o.json, ExitCodeFor(plan.error()), plan.error());
    return;
  }
  if (!o.png.empty()) {
    Status s = WritePlanPng(o.png, planner->Model(*profile), *plan,
                            "plan " + o.from + " -> " + o.to + "  " + profile->function);
    if (!s.ok()) {
      ctx.Fail(o.json, ExitCode::kFailure, s.error());
      return;
    }
  }
  nlohmann::json j = PlanJson(*plan);
  j["mesh"] = {{"source", source},
               {"faces", planner->graph().face_count()},
               {"vertices", planner->graph().mesh().vertices.size()},
               {"multi_level", planner->graph().multi_level()}};
  j["timings_ms"]["load"] = 1e3 * load_s;
  j["timings_ms"]["graph_build"] = 1e3 * graph_s;
  if (!o.png.empty()) j["png"] = o.png;
  if (o.json) {
    ctx.EmitJson(j);
    return;
  }
  std::ostream& out = *ctx.out;
  out << std::fixed << std::setprecision(2);
  out << "plan on " << source << " (" << planner->graph().face_count() << " faces), cost "
      << plan->cost_profile << ", " << planning::ToString(plan->algorithm) << " ("
      << planning::ToString(plan->direction) << ")\n";
  out << "  length " << plan->length_m << " m (raw " << plan->raw_length_m << " m), cost "
      << plan->cost << ", max slope " << RadToDeg(plan->max_slope_rad) << " deg\n";
  out << "  waypoints " << plan->waypoints.size() << " (raw " << plan->raw_waypoints.size()
      << "), nodes expanded " << plan->nodes_expanded << ", search " << 1e3 * plan->timings.search_s
      << " ms, total " << 1e3 * plan->timings.total_s << " ms\n";
  for (const auto& s : plan->segments) {
    out << "  segment " << s.index + 1 << ": " << s.length_m << " m, cost " << s.cost
        << ", max slope " << RadToDeg(s.max_slope_rad) << " deg, end (" << s.end_x_m << ", "
        << s.end_y_m << ", " << s.end_z_m << ") yaw " << RadToDeg(s.end_yaw_rad) << " deg\n";
  }
}

}  // namespace

terrain::DemRaster DemRasterFromIo(const io::Dem& dem) {
  terrain::DemRaster r;
  r.rows = dem.rows, r.cols = dem.cols;
  r.cell_x_m = dem.cell_size_x_m, r.cell_y_m = dem.cell_size_y_m;
  r.origin_x_m = dem.origin_x_m, r.origin_y_m = dem.origin_y_m;
  r.heights_m = dem.heights_m;
  for (size_t i = 0; i < r.heights_m.size(); ++i) {
    if (!dem.nodata_mask.empty() && dem.nodata_mask[i] != 0) r.heights_m[i] = std::nan("");
  }
  return r;
}

nlohmann::json PlanJson(const planning::PlanResult& plan) {
  nlohmann::json raw = nlohmann::json::array(), simp = nlohmann::json::array();
  for (const auto& w : plan.raw_waypoints) raw.push_back(Xyz(w.point));
  for (const auto& w : plan.waypoints) simp.push_back(Xyz(w.point));
  nlohmann::json segs = nlohmann::json::array();
  for (const auto& s : plan.segments) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : s.waypoints) pts.push_back(Xyz(p));
    segs.push_back({{"index", s.index},
                    {"length_m", s.length_m},
                    {"cost", s.cost},
                    {"max_slope_deg", RadToDeg(s.max_slope_rad)},
                    {"end_pose",
                     {{"x_m", s.end_x_m},
                      {"y_m", s.end_y_m},
                      {"z_m", s.end_z_m},
                      {"yaw_deg", RadToDeg(s.end_yaw_rad)}}},
                    {"waypoints", pts}});
  }
  auto loc = [](const planning::Location& l) {
    return nlohmann::json{{"point", Xyz(l.point)}, {"face", l.face}, {"levels", l.levels}};
  };
  return {{"cost_function", plan.cost_profile},
          {"algorithm", std::string(planning::ToString(plan.algorithm))},
          {"direction", std::string(planning::ToString(plan.direction))},
          {"start", loc(plan.start)},
          {"goal", loc(plan.goal)},
          {"raw_waypoints", raw},
          {"waypoints", simp},
          {"segments", segs},
          {"length_m", plan.length_m},
          {"raw_length_m", plan.raw_length_m},
          {"cost", plan.cost},
          {"max_slope_deg", RadToDeg(plan.max_slope_rad)},
          {"faces_on_path", plan.faces.size()},
          {"nodes_expanded", plan.nodes_expanded},
          {"edges_relaxed", plan.edges_relaxed},
          {"costs_computed", plan.costs_computed},
          {"simplify_runs_tested", plan.simplify_runs_tested},
          {"timings_ms",
           {{"locate", 1e3 * plan.timings.locate_s},
            {"search", 1e3 * plan.timings.search_s},
            {"simplify", 1e3 * plan.timings.simplify_s},
            {"segment", 1e3 * plan.timings.segment_s},
            {"plan_total", 1e3 * plan.timings.total_s}}}};
}

Status WritePlanPng(const std::filesystem::path& png, planning::CostModel& model,
                    const planning::PlanResult& plan, const std::string& title, int size_px,
                    int quantize) {
  planning::PathOverlay raw{"triangle centres", {}, {}, viz::Rgb{70, 70, 70}, 1.0, false, false};
  planning::PathOverlay simp{"simplified", {}, {}, viz::kBlack, 3.5, true, false};
  for (const auto& w : plan.raw_waypoints) {
    raw.points.push_back(w.point);
    raw.faces.push_back(w.face);
  }
  for (const auto& w : plan.waypoints) {
    simp.points.push_back(w.point);
    simp.faces.push_back(w.face);
  }
  planning::PlanPictureOptions opt;
  opt.width_px = opt.height_px = size_px;
  opt.quantize = quantize;
  opt.title = title;
  opt.slope_max_deg = RadToDeg(model.profile().limits.max_slope_rad);
  opt.has_endpoints = true;
  opt.start = plan.start.point.head<2>();
  opt.goal = plan.goal.point.head<2>();
  for (const auto& s : plan.segments) opt.segment_ends.emplace_back(s.end_x_m, s.end_y_m);
  return planning::WritePlanPicture(png, model, {raw, simp}, opt);
}

void AddPlanCommands(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<PlanOptions>();
  auto* cmd = app.add_subcommand(
      "plan", "plan a path on a mesh or a DEM: waypoints, simplification, 20-30 m segments");
  cmd->add_option("--mesh", o->mesh, "terrain mesh (PLY/OBJ/OFF), map frame");
  cmd->add_option("--dem", o->dem, "DEM raster (GeoTIFF, ...) made into a TIN");
  cmd->add_option("--from", o->from,
                  "start x,y[,z] in m (z picks the level of a multi-level mesh)");
  cmd->add_option("--to", o->to, "goal x,y[,z] in m");
  cmd->add_option("--cost", o->cost, "cost function NAME[:k=v,...] (see --list-costs)")
      ->capture_default_str();
  cmd->add_option("--algorithm", o->algorithm,
                  "astar_bidir (A* from both ends), astar, astar_alt, dijkstra, boost_dijkstra "
                  "or boost_astar")
      ->capture_default_str();
  cmd->add_option("--direction", o->direction,
                  "end a one-way search (astar, dijkstra, ...) grows from: auto (the sparser "
                  "end), forward or reverse; the path does not depend on it")
      ->capture_default_str();
  cmd->add_option("--segment-min", o->segment_min_m, "shortest segment, m")->capture_default_str();
  cmd->add_option("--segment-max", o->segment_max_m, "longest segment, m")->capture_default_str();
  cmd->add_flag("--no-simplify", o->no_simplify, "keep the triangle-centre waypoints");
  cmd->add_option("--dem-mode", o->dem_mode, "DEM to mesh: grid (every cell) or rtin")
      ->capture_default_str();
  cmd->add_option("--dem-error", o->dem_error_m, "RTIN vertical error bound, m")
      ->capture_default_str();
  cmd->add_option("--png", o->png, "picture of the plan over the shaded terrain");
  cmd->add_flag("--list-costs", o->list_costs, "list the cost functions and their parameters");
  cmd->add_flag("--json", o->json, "machine-readable output on stdout");
  cmd->callback([o, &ctx] { RunPlan(*o, ctx); });
}

}  // namespace terramesh::ground
