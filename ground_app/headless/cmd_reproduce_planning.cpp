// `ground_app reproduce planning`: the paper's path-planning example in simulation (seed §4;
// docs/results/planning.md).
//   reproduce planning [--out DIR] [--json]
// On the default simulated world, (15, 5) -> (80, 100) m with the paper's distance + slope cost:
// the triangle-centre waypoints (Figure 9a) and the simplified trajectory (Figure 9b), then the
// slope-minimising path against the distance-only one (Figure 10), with A* against Dijkstra. On
// the ERC MarsYard heightmap (when ../shared/data is there): a plan across the yard that keeps
// off its slopes steeper than the limit. Writes PNGs and planning_results.md to DIR.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <random>
#include <sstream>

#include "common/io/dem_io.hpp"
#include "common/planning/plan_picture.hpp"
#include "common/planning/planner.hpp"
#include "common/sim/lidar.hpp"
#include "common/sim/world.hpp"
#include "common/terrain/composite_map.hpp"
#include "common/terrain/dem_mesh.hpp"
#include "common/terrain/pipeline.hpp"
#include "ground_app/headless/commands.hpp"

namespace terramesh::ground {

// Defined in cmd_plan.cpp.
nlohmann::json PlanJson(const planning::PlanResult& plan);
Status WritePlanPng(const std::filesystem::path& png, planning::CostModel& model,
                    const planning::PlanResult& plan, const std::string& title, int size_px = 1200,
                    int quantize = 1);
terrain::DemRaster DemRasterFromIo(const io::Dem& dem);

namespace {

struct ReproducePlanningOptions {
  std::string out = "out/planning";
  std::string data = "../shared/data";
  bool json = false;
};

std::string Fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// The ground under a path, sampled every 0.1 m from the world's truth: the slope of the height
// field (craters, relief; rocks apart), the climb, and the rocks the path drives over (all lower
// than the step limit, or the footprint check would have refused them).
struct GroundProfile {
  double mean_slope_deg = 0.0, max_slope_deg = 0.0, p95_slope_deg = 0.0, climb_m = 0.0;
  int32_t rocks_crossed = 0;
  double tallest_rock_crossed_m = 0.0;
};
GroundProfile ProfileOf(const sim::World& world, const std::vector<planning::Waypoint>& path) {
  std::vector<double> slopes;
  std::vector<size_t> rocks;
  double last_z = std::nan("");
  GroundProfile g;
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d a = path[i - 1].point, b = path[i].point;
    const double len = (b - a).head<2>().norm();
    for (double s = 0.0; s < len; s += 0.1) {
      const Eigen::Vector3d p = a + (s / len) * (b - a);
      if (!world.ground.Contains(p.x(), p.y())) continue;
      const Eigen::Vector3d n = world.ground.Normal(p.x(), p.y());
      slopes.push_back(RadToDeg(std::acos(std::clamp(n.z(), -1.0, 1.0))));
      auto z = world.GroundHeight(p.x(), p.y());
      if (z.ok() && std::isfinite(last_z)) g.climb_m += std::abs(*z - last_z);
      if (z.ok()) last_z = *z;
      for (size_t r = 0; r < world.rocks.size(); ++r) {
        const sim::Rock& k = world.rocks[r];
        const double dx = p.x() - k.x_m, dy = p.y() - k.y_m;
        const double u = (dx * std::cos(k.yaw_rad) + dy * std::sin(k.yaw_rad)) / k.semi_axis_a_m;
        const double v = (-dx * std::sin(k.yaw_rad) + dy * std::cos(k.yaw_rad)) / k.semi_axis_b_m;
        if (u * u + v * v <= 1.0) rocks.push_back(r);
      }
    }
  }
  std::sort(rocks.begin(), rocks.end());
  rocks.erase(std::unique(rocks.begin(), rocks.end()), rocks.end());
  g.rocks_crossed = static_cast<int32_t>(rocks.size());
  for (size_t r : rocks)
    g.tallest_rock_crossed_m = std::max(g.tallest_rock_crossed_m, world.rocks[r].height_m);
  if (slopes.empty()) return g;
  double sum = 0.0;
  for (double s : slopes) sum += s, g.max_slope_deg = std::max(g.max_slope_deg, s);
  g.mean_slope_deg = sum / static_cast<double>(slopes.size());
  std::sort(slopes.begin(), slopes.end());
  g.p95_slope_deg = slopes[static_cast<size_t>(0.95 * static_cast<double>(slopes.size() - 1))];
  return g;
}

// Faces steeper than the limit under the straight line start -> goal (what the plan avoided).
int64_t SteepFacesOnStraightLine(const planning::Planner& planner, const Eigen::Vector2d& a,
                                 const Eigen::Vector2d& b, double limit_rad) {
  std::vector<int32_t> seen;
  const double len = (b - a).norm();
  for (double s = 0.0; s <= len; s += 0.05) {
    const Eigen::Vector2d p = a + (s / len) * (b - a);
    for (int32_t f : planner.locator().FacesAt(p.x(), p.y())) {
      if (planner.graph().SlopeRad(f) > limit_rad) seen.push_back(f);
    }
  }
  std::sort(seen.begin(), seen.end());
  return std::unique(seen.begin(), seen.end()) - seen.begin();
}

Eigen::AlignedBox2d PathBox(const std::vector<planning::Waypoint>& path, double margin) {
  Eigen::AlignedBox2d box;
  for (const auto& w : path) box.extend(w.point.head<2>());
  box.min() -= Eigen::Vector2d::Constant(margin);
  box.max() += Eigen::Vector2d::Constant(margin);
  return box;
}

planning::PathOverlay Overlay(const std::vector<planning::Waypoint>& path, std::string name,
                              viz::Rgb color, double width, bool by_slope, bool points) {
  planning::PathOverlay o{std::move(name), {}, {}, color, width, by_slope, points};
  for (const auto& w : path) {
    o.points.push_back(w.point);
    o.faces.push_back(w.face);
  }
  return o;
}

// A coarse, noisy "orbital" DEM of the world: its ground every cell_m plus Gaussian noise.
terrain::DemRaster CoarseDem(const sim::World& world, double cell_m, double noise_m,
                             uint64_t seed) {
  terrain::DemRaster d;
  d.cols = d.rows = static_cast<int32_t>(std::lround(world.config.size_m / cell_m)) + 1;
  d.cell_x_m = d.cell_y_m = cell_m;
  d.origin_x_m = -0.5 * cell_m;
  d.origin_y_m = world.config.size_m + 0.5 * cell_m;
  d.heights_m.resize(static_cast<size_t>(d.rows) * static_cast<size_t>(d.cols));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  for (int32_t r = 0; r < d.rows; ++r) {
    for (int32_t c = 0; c < d.cols; ++c) {
      const Eigen::Vector2d p = d.CellCentre(r, c);
      auto z = world.GroundHeight(std::clamp(p.x(), 0.0, world.config.size_m),
                                  std::clamp(p.y(), 0.0, world.config.size_m));
      d.heights_m[static_cast<size_t>(r * d.cols + c)] = (z.ok() ? *z : 0.0) + noise(rng);
    }
  }
  return d;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

CLI::App* ReproduceGroup(CLI::App& app) {
  const std::vector<CLI::App*> found =
      app.get_subcommands([](CLI::App* a) { return a->get_name() == "reproduce"; });
  if (!found.empty()) return found.front();
  CLI::App* group =
      app.add_subcommand("reproduce", "reproduce the paper's experiments in simulation");
  group->require_subcommand(1);
  return group;
}

void RunReproducePlanning(const ReproducePlanningOptions& o, CommandContext& ctx) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    ctx.Fail(o.json, ExitCode::kFailure, Internal("cannot create " + o.out + ": " + ec.message()));
    return;
  }
  auto fail = [&](const Error& e) { ctx.Fail(o.json, ExitCodeFor(e), e); };
  ctx.Progress(o.json, 0.0, "world");
  auto t0 = std::chrono::steady_clock::now();
  auto world = sim::GenerateWorld(sim::WorldConfig{});
  if (!world.ok()) return fail(world.error());
  const double world_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ctx.Progress(o.json, 0.1, "graph");
  t0 = std::chrono::steady_clock::now();
  auto planner = planning::Planner::Create(world->mesh);
  if (!planner.ok()) return fail(planner.error());
  const double graph_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The paper's example: (15, 5) -> (80, 100) m; the rover's z from the ground it stands on.
  planning::PlanRequest req;
  req.start_x_m = 15.0, req.start_y_m = 5.0, req.goal_x_m = 80.0, req.goal_y_m = 100.0;
  req.start_z_m = world->GroundHeight(15.0, 5.0).value();
  req.goal_z_m = world->GroundHeight(80.0, 100.0).value();
  auto slope_cost = planning::ParseCostProfile("distance_slope");
  auto distance_cost = planning::ParseCostProfile("distance");
  if (!slope_cost.ok()) return fail(slope_cost.error());
  ctx.Progress(o.json, 0.2, "plan distance + slope (A*, cold)");
  req.algorithm = planning::SearchAlgorithm::kAStar;
  auto cold = planner->Plan(*slope_cost, req);  // computes the costs it needs
  if (!cold.ok()) return fail(cold.error());
  auto astar = planner->Plan(*slope_cost, req);  // the same, costs cached
  ctx.Progress(o.json, 0.4, "plan distance + slope (Dijkstra)");
  req.algorithm = planning::SearchAlgorithm::kDijkstra;
  auto dijkstra = planner->Plan(*slope_cost, req);
  ctx.Progress(o.json, 0.45, "plan distance + slope (A* with landmarks)");
  req.algorithm = planning::SearchAlgorithm::kAStarLandmarks;
  auto alt_first = planner->Plan(*slope_cost, req);  // prepares the landmarks
  auto alt = planner->Plan(*slope_cost, req);
  if (!alt_first.ok() || !alt.ok()) return fail(!alt.ok() ? alt.error() : alt_first.error());
  ctx.Progress(o.json, 0.48, "plan distance + slope (bidirectional A*)");
  req.algorithm = planning::SearchAlgorithm::kBidirectionalAStar;
  auto bidir = planner->Plan(*slope_cost, req);
  if (!bidir.ok()) return fail(bidir.error());
  req.algorithm = planning::SearchAlgorithm::kAStar;
  ctx.Progress(o.json, 0.5, "plan distance only");
  auto shortest = planner->Plan(*distance_cost, req);
  if (!astar.ok() || !dijkstra.ok() || !shortest.ok()) {
    return fail(!astar.ok() ? astar.error() : !dijkstra.ok() ? dijkstra.error() : shortest.error());
  }
  planning::CostModel& model = planner->Model(*slope_cost);
  const GroundProfile g_slope = ProfileOf(*world, astar->waypoints);
  const GroundProfile g_short = ProfileOf(*world, shortest->waypoints);

  ctx.Progress(o.json, 0.6, "pictures");
  const fs::path dir(o.out);
  planning::PlanPictureOptions pic;
  pic.width_px = pic.height_px = 1000;
  pic.quantize = 12;  // the pictures go into docs/: keep the PNGs small
  pic.slope_max_deg = 25.0;
  pic.has_endpoints = true;
  pic.start = astar->start.point.head<2>();
  pic.goal = astar->goal.point.head<2>();
  // Figure 9a: the triangle centres, and a close-up of their saw-tooth near the start.
  pic.title = "Figure 9a: waypoints at the triangle centres (" +
              std::to_string(astar->raw_waypoints.size()) + ")";
  pic.crop = PathBox(astar->raw_waypoints, 4.0);
  Status s = planning::WritePlanPicture(
      dir / "fig9a_raw.png", model,
      {Overlay(astar->raw_waypoints, "triangle centres", viz::kBlack, 1.5, false, false)}, pic);
  if (!s.ok()) return fail(s.error());
  planning::PlanPictureOptions zoom = pic;
  zoom.title = "Figure 9a (detail): the saw-tooth of triangle centres";
  zoom.crop = Eigen::AlignedBox2d(Eigen::Vector2d(13.0, 3.0), Eigen::Vector2d(25.0, 15.0));
  s = planning::WritePlanPicture(
      dir / "fig9a_detail.png", model,
      {Overlay(astar->raw_waypoints, "triangle centres", viz::kBlack, 2.0, false, true),
       Overlay(astar->waypoints, "simplified", viz::kBlue, 3.0, false, false)},
      zoom);
  if (!s.ok()) return fail(s.error());
  // Figure 9b (the paper's "Figure 7b"): after simplification, with the segments.
  planning::PlanPictureOptions simp = pic;
  simp.title = "Figure 9b: simplified trajectory (" + std::to_string(astar->waypoints.size()) +
               " waypoints), " + std::to_string(astar->segments.size()) + " segments";
  for (const auto& sg : astar->segments) simp.segment_ends.emplace_back(sg.end_x_m, sg.end_y_m);
  s = planning::WritePlanPicture(
      dir / "fig9b_simplified.png", model,
      {Overlay(astar->raw_waypoints, "triangle centres", viz::Rgb{90, 90, 90}, 1.0, false, false),
       Overlay(astar->waypoints, "simplified", viz::kBlack, 3.5, true, false)},
      simp);
  if (!s.ok()) return fail(s.error());
  // Figure 10: the slope-minimising path against the shortest one, over the whole world.
  planning::PlanPictureOptions f10 = pic;
  f10.crop = Eigen::AlignedBox2d();
  f10.title = "Figure 10: distance + slope (by slope) vs distance only (grey)";
  s = planning::WritePlanPicture(
      dir / "fig10_slope.png", model,
      {Overlay(shortest->waypoints, "distance only", viz::Rgb{60, 60, 60}, 2.5, false, false),
       Overlay(astar->waypoints, "distance + slope", viz::kBlack, 3.5, true, false)},
      f10);
  if (!s.ok()) return fail(s.error());

  nlohmann::json result;
  result["world"] = {{"faces", planner->graph().face_count()},
                     {"rocks", world->rocks.size()},
                     {"generate_ms", 1e3 * world_s},
                     {"graph_build_ms", 1e3 * graph_s}};
  result["paper_example"] = PlanJson(*astar);
  result["paper_example"]["first_plan_ms"] = 1e3 * cold->timings.total_s;
  result["paper_example"]["first_plan_costs_computed"] = cold->costs_computed;
  result["paper_example"]["ground"] = {{"mean_slope_deg", g_slope.mean_slope_deg},
                                       {"p95_slope_deg", g_slope.p95_slope_deg},
                                       {"max_slope_deg", g_slope.max_slope_deg},
                                       {"climb_m", g_slope.climb_m},
                                       {"rocks_crossed", g_slope.rocks_crossed},
                                       {"tallest_rock_crossed_m", g_slope.tallest_rock_crossed_m}};
  result["dijkstra"] = {{"nodes_expanded", dijkstra->nodes_expanded},
                        {"cost", dijkstra->cost},
                        {"search_ms", 1e3 * dijkstra->timings.search_s}};
  result["astar_vs_dijkstra_nodes"] =
      static_cast<double>(dijkstra->nodes_expanded) / static_cast<double>(astar->nodes_expanded);
  result["astar_alt"] = {
      {"nodes_expanded", alt->nodes_expanded},
      {"cost", alt->cost},
      {"search_ms", 1e3 * alt->timings.search_s},
      {"landmark_prepare_ms", 1e3 * (alt_first->timings.search_s - alt->timings.search_s)}};
  result["astar_alt_vs_dijkstra_nodes"] =
      static_cast<double>(dijkstra->nodes_expanded) / static_cast<double>(alt->nodes_expanded);
  result["astar_bidir"] = {{"nodes_expanded", bidir->nodes_expanded},
                           {"cost", bidir->cost},
                           {"search_ms", 1e3 * bidir->timings.search_s}};
  result["astar_bidir_vs_dijkstra_nodes"] =
      static_cast<double>(dijkstra->nodes_expanded) / static_cast<double>(bidir->nodes_expanded);
  result["distance_only"] = {{"length_m", shortest->length_m},
                             {"max_slope_deg", RadToDeg(shortest->max_slope_rad)},
                             {"mean_slope_deg", g_short.mean_slope_deg},
                             {"p95_slope_deg", g_short.p95_slope_deg},
                             {"climb_m", g_short.climb_m},
                             {"rocks_crossed", g_short.rocks_crossed},
                             {"tallest_rock_crossed_m", g_short.tallest_rock_crossed_m}};

  // The composite map (seed §4): a coarse noisy DEM refined by scans along the route, replanned
  // after each scan; the last update against a full rebuild.
  ctx.Progress(o.json, 0.7, "composite map");
  std::ostringstream cm;
  {
    const terrain::DemRaster coarse = CoarseDem(*world, 2.0, 0.1, 3);
    auto map = terrain::CompositeMap::Create(coarse);
    if (!map.ok()) return fail(map.error());
    auto lidar = sim::LidarSimulator::Create(*world, sim::LidarConfig{});
    if (!lidar.ok()) return fail(lidar.error());
    planning::PlanRequest creq;
    creq.start_x_m = 15.0, creq.start_y_m = 5.0, creq.goal_x_m = 80.0, creq.goal_y_m = 100.0;
    auto plan_on = [&](const TriangleMesh& mesh, double* build_s) -> Result<planning::PlanResult> {
      const auto tg = std::chrono::steady_clock::now();
      auto p = planning::Planner::Create(mesh);
      if (!p.ok()) return p.error();
      *build_s = Seconds(tg);
      return p->Plan(*slope_cost, creq);
    };
    double g0 = 0.0;
    auto dem_plan = plan_on(map->Mesh(), &g0);
    if (!dem_plan.ok()) return fail(dem_plan.error());
    cm << "\n## The composite map\n\n"
       << "A coarse orbital DEM of the world (2 m cells, Gaussian noise sigma 0.1 m: "
       << map->base().faces.size() << " faces), refined by four simulated scans along the route "
       << "(terrain pipeline, decimated), replanned after each:\n\n"
       << "| map | faces | update | graph | plan | length | cost |\n|---|---|---|---|---|---|---|\n"
       << "| DEM only | " << map->base().faces.size() << " | - | " << Fmt(1e3 * g0, 1) << " ms | "
       << Fmt(1e3 * dem_plan->timings.total_s, 1) << " ms | " << Fmt(dem_plan->length_m, 1)
       << " m | " << Fmt(dem_plan->cost, 1) << " |\n";
    std::vector<TriangleMesh> scans;
    const Eigen::Vector2d a(15, 5), b(80, 100);
    const double yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
    nlohmann::json updates = nlohmann::json::array();
    planning::PlanResult last_plan;
    TriangleMesh last_mesh;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d p = a + (0.22 * k) * (b - a);
      auto base = sim::RoverPoseOnGround(*world, p.x(), p.y(), yaw);
      if (!base.ok()) return fail(base.error());
      auto scan = lidar->AcquireFromBase(*base, 100 + static_cast<uint64_t>(k));
      if (!scan.ok()) return fail(scan.error());
      scan->id = k;
      auto mesh = terrain::BuildTerrainMesh(*scan);
      if (!mesh.ok()) return fail(mesh.error());
      scans.push_back(mesh->mesh);
      auto up = map->AddScan(k, mesh->mesh);
      if (!up.ok()) return fail(up.error());
      const auto ta = std::chrono::steady_clock::now();
      last_mesh = map->Mesh();
      const double assemble_s = Seconds(ta);
      double gs = 0.0;
      auto pl = plan_on(last_mesh, &gs);
      if (!pl.ok()) return fail(pl.error());
      cm << "| + scan " << k + 1 << " (" << mesh->mesh.faces.size() << " faces; "
         << up->base_faces_replaced << " base faces replaced, " << up->stitch_faces
         << " stitch faces) | " << last_mesh.faces.size() << " | "
         << Fmt(1e3 * (up->time_s + assemble_s), 1) << " ms | " << Fmt(1e3 * gs, 1) << " ms | "
         << Fmt(1e3 * pl->timings.total_s, 1) << " ms | " << Fmt(pl->length_m, 1) << " m | "
         << Fmt(pl->cost, 1) << " |\n";
      updates.push_back({{"scan", k},
                         {"scan_faces", mesh->mesh.faces.size()},
                         {"update_ms", 1e3 * up->time_s},
                         {"assemble_ms", 1e3 * assemble_s},
                         {"graph_ms", 1e3 * gs},
                         {"plan_ms", 1e3 * pl->timings.total_s},
                         {"faces", last_mesh.faces.size()},
                         {"regions", map->region_count()},
                         {"length_m", pl->length_m},
                         {"cost", pl->cost}});
      last_plan = std::move(*pl);
    }
    // The same map from scratch: the reference for the last incremental update.
    const auto tr = std::chrono::steady_clock::now();
    auto fresh = terrain::CompositeMap::Create(coarse);
    if (!fresh.ok()) return fail(fresh.error());
    for (size_t k = 0; k < scans.size(); ++k) {
      auto up = fresh->AddScan(static_cast<int32_t>(k), scans[k]);
      if (!up.ok()) return fail(up.error());
    }
    const TriangleMesh rebuilt = fresh->Mesh();
    const double rebuild_s = Seconds(tr);
    cm << "\nThe last update took " << Fmt(updates.back()["update_ms"].get<double>(), 1)
       << " ms against " << Fmt(1e3 * rebuild_s, 1) << " ms to rebuild the composite from the DEM "
       << "and all four scans ("
       << (rebuilt.faces.size() == last_mesh.faces.size() ? "same" : "a different")
       << " face count, " << rebuilt.faces.size() << "); " << map->region_count()
       << " regions.\n\n![Composite map](composite_plan.png)\n";
    result["composite"] = {
        {"base_faces", map->base().faces.size()},
        {"dem_only_plan", {{"length_m", dem_plan->length_m}, {"cost", dem_plan->cost}}},
        {"updates", updates},
        {"full_rebuild_ms", 1e3 * rebuild_s}};
    // The picture: base grey, scans blue, stitch faces yellow; the composite plan and the DEM's.
    auto cplanner = planning::Planner::Create(last_mesh);
    if (!cplanner.ok()) return fail(cplanner.error());
    planning::CostModel& cmodel = cplanner->Model(*slope_cost);
    planning::PlanPictureOptions cp = pic;
    cp.crop = Eigen::AlignedBox2d();
    cp.title = "Composite: 2 m DEM (grey) + 4 scans (blue), stitched (yellow); plans";
    cp.face_colors.resize(last_mesh.faces.size());
    for (size_t f = 0; f < last_mesh.faces.size(); ++f) {
      const int32_t src = last_mesh.face_source[f];
      cp.face_colors[f] = src == terrain::kDemSource      ? viz::Rgb{205, 205, 200}
                          : src == terrain::kStitchSource ? viz::Rgb{235, 205, 60}
                                                          : viz::Rgb{150, 185, 235};
    }
    cp.legend = {{"DEM", {205, 205, 200}}, {"scans", {150, 185, 235}}, {"stitch", {235, 205, 60}}};
    std::vector<planning::Waypoint> dem_path = dem_plan->waypoints;
    for (auto& w : dem_path) w.face = -1;  // faces of another mesh: drawn in one colour
    s = planning::WritePlanPicture(
        dir / "composite_plan.png", cmodel,
        {Overlay(dem_path, "on the DEM only", viz::Rgb{90, 90, 90}, 2.0, false, false),
         Overlay(last_plan.waypoints, "on the composite", viz::kBlack, 3.0, true, false)},
        cp);
    if (!s.ok()) return fail(s.error());
  }

  // The ERC MarsYard heightmap: a plan across the yard that keeps off its steep slopes.
  std::string marsyard_md;
  const fs::path yard = fs::path(o.data) / "terrain/erc_marsyard/marsyard2022_terrain_hm.tif";
  if (fs::exists(yard)) {
    ctx.Progress(o.json, 0.8, "MarsYard");
    auto dem = io::ReadDem(yard);
    if (!dem.ok()) return fail(dem.error());
    auto mesh = terrain::DemToMesh(DemRasterFromIo(*dem));
    if (!mesh.ok()) return fail(mesh.error());
    auto yard_planner = planning::Planner::Create(std::move(*mesh));
    if (!yard_planner.ok()) return fail(yard_planner.error());
    planning::PlanRequest yr;
    yr.start_x_m = -21.0, yr.start_y_m = -21.0, yr.goal_x_m = 21.0, yr.goal_y_m = 21.0;
    auto yp = yard_planner->Plan(*slope_cost, yr);
    if (!yp.ok()) return fail(yp.error());
    planning::CostModel& ym = yard_planner->Model(*slope_cost);
    int64_t steep = 0, impassable = 0;
    for (int32_t f = 0; f < yard_planner->graph().face_count(); ++f) {
      steep += yard_planner->graph().SlopeRad(f) > slope_cost->limits.max_slope_rad ? 1 : 0;
      impassable += ym.Passable(f) ? 0 : 1;
    }
    const int64_t crossed_by_line =
        SteepFacesOnStraightLine(*yard_planner, {yr.start_x_m, yr.start_y_m},
                                 {yr.goal_x_m, yr.goal_y_m}, slope_cost->limits.max_slope_rad);
    s = WritePlanPng(dir / "marsyard_plan.png", ym, *yp,
                     "ERC MarsYard: (-21, -21) -> (21, 21), distance + slope, limit 25 deg", 1000,
                     12);
    if (!s.ok()) return fail(s.error());
    result["marsyard"] = PlanJson(*yp);
    result["marsyard"]["faces"] = yard_planner->graph().face_count();
    result["marsyard"]["faces_steeper_than_limit"] = steep;
    result["marsyard"]["faces_impassable"] = impassable;
    result["marsyard"]["steep_faces_on_straight_line"] = crossed_by_line;
    std::ostringstream m;
    m << "\n## ERC MarsYard heightmap\n\n"
      << "257 x 257 samples at 0.195 m (" << yard_planner->graph().face_count() << " faces), "
      << steep << " faces steeper than 25 deg, " << impassable
      << " impassable with the footprint. The straight line (-21, -21) -> (21, 21) crosses "
      << crossed_by_line << " faces steeper than 25 deg; the plan: " << Fmt(yp->length_m, 1)
      << " m (straight line " << Fmt(std::hypot(42.0, 42.0), 1) << " m), steepest face under it "
      << Fmt(RadToDeg(yp->max_slope_rad), 1) << " deg, " << yp->segments.size() << " segments, "
      << yp->nodes_expanded << " nodes expanded, plan " << Fmt(1e3 * yp->timings.total_s, 1)
      << " ms.\n\n![MarsYard plan](marsyard_plan.png)\n";
    marsyard_md = m.str();
  }

  std::ofstream md(dir / "planning_results.md");
  md << "# Path planning: the paper's example (seed §4)\n\n"
     << "Default simulated world (120 m x 120 m, " << planner->graph().face_count()
     << " faces with rocks), (15, 5) -> (80, 100) m, cost `" << astar->cost_profile << "`.\n\n"
     << "| figure | value |\n|---|---|\n"
     << "| waypoints at triangle centres (Fig. 9a) | " << astar->raw_waypoints.size() << " |\n"
     << "| waypoints after simplification (Fig. 9b) | " << astar->waypoints.size() << " |\n"
     << "| length raw / simplified | " << Fmt(astar->raw_length_m, 1) << " m / "
     << Fmt(astar->length_m, 1) << " m |\n"
     << "| segments (20-30 m) | " << astar->segments.size() << " |\n"
     << "| optimal cost | " << Fmt(astar->cost, 2) << " |\n"
     << "| steepest face under the path | " << Fmt(RadToDeg(astar->max_slope_rad), 1)
     << " deg (limit 25) |\n"
     << "| nodes expanded: A* / Dijkstra | " << astar->nodes_expanded << " / "
     << dijkstra->nodes_expanded << " (x" << Fmt(result["astar_vs_dijkstra_nodes"], 2)
     << " fewer) |\n"
     << "| nodes expanded: A* with 8 landmarks (ALT) | " << alt->nodes_expanded << " (x"
     << Fmt(result["astar_alt_vs_dijkstra_nodes"], 2) << " fewer than Dijkstra; landmarks "
     << Fmt(result["astar_alt"]["landmark_prepare_ms"], 0) << " ms once per map and cost) |\n"
     << "| nodes expanded: bidirectional A* (both ends, average potentials) | "
     << bidir->nodes_expanded << " (x" << Fmt(result["astar_bidir_vs_dijkstra_nodes"], 2)
     << " fewer than Dijkstra; no preparation) |\n"
     << "| optimal cost: A* / A* ALT / bidirectional A* / Dijkstra | " << Fmt(astar->cost, 4)
     << " / " << Fmt(alt->cost, 4) << " / " << Fmt(bidir->cost, 4) << " / "
     << Fmt(dijkstra->cost, 4) << " |\n"
     << "| plan time (costs cached / first plan) | " << Fmt(1e3 * astar->timings.total_s, 1)
     << " ms / " << Fmt(1e3 * cold->timings.total_s, 1) << " ms |\n\n"
     << "Figure 10, ground under the path (the world's height field every 0.1 m; rocks "
        "counted apart):\n\n"
     << "| cost | length | mean slope | 95th pct slope | max slope | climb | rocks driven over "
        "(tallest) |\n"
     << "|---|---|---|---|---|---|---|\n"
     << "| distance + slope | " << Fmt(astar->length_m, 1) << " m | "
     << Fmt(g_slope.mean_slope_deg, 1) << " deg | " << Fmt(g_slope.p95_slope_deg, 1) << " deg | "
     << Fmt(g_slope.max_slope_deg, 1) << " deg | " << Fmt(g_slope.climb_m, 1) << " m | "
     << g_slope.rocks_crossed << " (" << Fmt(g_slope.tallest_rock_crossed_m, 2) << " m) |\n"
     << "| distance only | " << Fmt(shortest->length_m, 1) << " m | "
     << Fmt(g_short.mean_slope_deg, 1) << " deg | " << Fmt(g_short.p95_slope_deg, 1) << " deg | "
     << Fmt(g_short.max_slope_deg, 1) << " deg | " << Fmt(g_short.climb_m, 1) << " m | "
     << g_short.rocks_crossed << " (" << Fmt(g_short.tallest_rock_crossed_m, 2) << " m) |\n\n"
     << "![Figure 9a](fig9a_raw.png)\n![Figure 9a detail](fig9a_detail.png)\n"
     << "![Figure 9b](fig9b_simplified.png)\n![Figure 10](fig10_slope.png)\n"
     << cm.str() << marsyard_md;
  md.close();
  if (!md) return fail(Internal("cannot write " + (dir / "planning_results.md").string()));
  result["out"] = o.out;
  ctx.EndProgress(o.json);
  if (o.json) {
    ctx.EmitJson(result);
  } else {
    std::ifstream in(dir / "planning_results.md");
    *ctx.out << in.rdbuf();
  }
}

}  // namespace

void AddReproducePlanningCommands(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ReproducePlanningOptions>();
  auto* cmd = ReproduceGroup(app)->add_subcommand(
      "planning",
      "seed §4: (15, 5) -> (80, 100) m with distance + slope (Figures 9a, 9b, 10), and a plan "
      "across the ERC MarsYard");
  cmd->add_option("--out", o->out, "folder for the PNGs and planning_results.md")
      ->capture_default_str();
  cmd->add_option("--data", o->data, "the shared data folder (for the MarsYard heightmap)")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "NDJSON progress events, then the result");
  cmd->callback([o, &ctx] { RunReproducePlanning(*o, ctx); });
}

}  // namespace terramesh::ground
