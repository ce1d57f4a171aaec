// `ground_app mission ...`: mission files run headless (docs/operator-guide.md, "Mission files").
//   mission check FILE [--json]
//   mission run FILE [--server HOST:PORT] [--archive FILE.db] [--picture FILE.png|-] [--json]
//               [--connect-timeout S] [--call-timeout S]
// Exit codes: 0 every goal reached; 1 the mission failed (the reason is printed) or was
// interrupted (Ctrl-C: it stays running in the archive and `mission run` resumes it); 2 a bad
// mission file (FILE:LINE: field: problem), flag or archive.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <memory>
#include <ostream>

#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/link_options.hpp"
#include "ground_app/link/mission_runner.hpp"
#include "ground_app/link/rover_link.hpp"
#include "ground_app/model/mission_file.hpp"

namespace terramesh::ground {
namespace {

using nlohmann::json;

std::atomic<bool> g_interrupted{false};

extern "C" void OnInterrupt(int) { g_interrupted.store(true); }

json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json SummaryJson(const MissionResult& r) {
  const StageTimes& t = r.times;
  json j = {{"mission_id", r.mission_id},
            {"outcome", r.outcome == MissionOutcome::kGoalReached ? "goal_reached"
                        : r.outcome == MissionOutcome::kFailed    ? "failed"
                                                                  : "interrupted"},
            {"reason", r.reason},
            {"resumed", r.resumed},
            {"archive", r.archive_path},
            {"picture", r.picture_path.empty() ? json(nullptr) : json(r.picture_path)},
            {"goals", r.goals},
            {"goals_reached", r.goals_reached},
            {"cycles", r.cycles},
            {"scans", r.scans},
            {"plans", r.plans},
            {"segments_driven", r.segments_driven},
            {"distance_driven_m", r.distance_driven_m},
            {"link_losses", r.link_losses},
            {"sessions", r.sessions},
            {"final_estimated_m", Vec(r.final_estimated_m)},
            {"final_true_m", r.final_true_m ? Vec(*r.final_true_m) : json(nullptr)},
            {"final_estimate_error_m",
             r.final_estimate_error_m ? json(*r.final_estimate_error_m) : json(nullptr)},
            {"final_to_goal_estimated_m", r.final_to_goal_estimated_m},
            {"final_to_goal_true_m",
             r.final_to_goal_true_m ? json(*r.final_to_goal_true_m) : json(nullptr)},
            {"stage_s",
             {{"scan", t.scan_s},
              {"mesh", t.mesh_s},
              {"localize", t.localize_s},
              {"plan", t.plan_s},
              {"approve", t.approve_s},
              {"execute", t.execute_s},
              {"archive", t.archive_s},
              {"link", t.link_s}}},
            {"wall_s", r.wall_s}};
  return j;
}

struct MissionCheckOptions {
  std::string file;
  bool json = false;
};

void RunMissionCheck(const MissionCheckOptions& o, CommandContext& ctx) {
  auto spec = LoadMissionFile(o.file);
  if (!spec.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, spec.error());
    return;
  }
  if (o.json) {
    json goals = json::array();
    for (const auto& g : spec->goals) {
      goals.push_back({{"x_m", g.x_m}, {"y_m", g.y_m}, {"tolerance_m", g.tolerance_m}});
    }
    ctx.EmitJson({{"file", o.file},
                  {"name", spec->name},
                  {"hash", spec->hash},
                  {"goals", std::move(goals)},
                  {"cost_function", spec->cost_function},
                  {"approval_policy", std::string(ToString(spec->approval.policy))},
                  {"max_segments", spec->limits.max_segments},
                  {"max_time_s", spec->limits.max_time_s}});
    return;
  }
  *ctx.out << o.file << ": mission '" << spec->name << "', " << spec->goals.size()
           << (spec->goals.size() == 1 ? " goal" : " goals") << ", cost function "
           << spec->cost_function << ", approval " << ToString(spec->approval.policy)
           << ", at most " << spec->limits.max_segments << " segments and "
           << spec->limits.max_time_s << " s: valid\n";
}

struct MissionRunCliOptions {
  LinkCredentialFlags link;
  std::string file;
  std::string server;
  std::string archive;
  std::string picture;
  bool json = false;
  double connect_timeout_s = 5.0;
  double call_timeout_s = 600.0;
};

void RunMissionRun(const MissionRunCliOptions& o, CommandContext& ctx) {
  auto spec = LoadMissionFile(o.file);
  if (!spec.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, spec.error());
    return;
  }
  g_interrupted.store(false);
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);

  MissionRunOptions options;
  options.server = o.server;
  options.archive = o.archive;
  options.picture = o.picture;
  options.on_event = [&](const MissionEvent& e) {
    if (e.kind == "progress") {
      if (o.json) {
        ctx.EmitJson({{"progress", e.fraction}, {"stage", e.message}});
      } else if (ctx.err_is_terminal) {
        *ctx.err << "\rcycle " << e.cycle << " | " << e.segments_driven << " segments, "
                 << std::fixed << std::setprecision(1) << e.distance_driven_m << " m driven | "
                 << (e.to_goal_m >= 0.0 ? std::to_string(static_cast<int>(e.to_goal_m + 0.5))
                                        : std::string("?"))
                 << " m to goal " << e.goal_index << " | " << e.message << " "
                 << std::setprecision(0) << 100.0 * std::max(0.0, e.fraction) << " %   "
                 << std::flush;
      }
      return !g_interrupted.load();
    }
    if (o.json) {
      ctx.EmitJson({{"event", e.kind},
                    {"message", e.message},
                    {"cycle", e.cycle},
                    {"goal_index", e.goal_index},
                    {"segments_driven", e.segments_driven},
                    {"distance_driven_m", e.distance_driven_m},
                    {"to_goal_m", e.to_goal_m >= 0.0 ? json(e.to_goal_m) : json(nullptr)},
                    {"position_m", Vec(e.position_m)},
                    {"yaw_deg", RadToDeg(e.yaw_rad)}});
    } else {
      if (ctx.err_is_terminal) *ctx.err << "\r\033[K" << std::flush;
      *ctx.out << "[" << e.kind << "] " << e.message << std::endl;
    }
    return !g_interrupted.load();
  };
  options.ask_operator = [&](const std::string& prompt) {
    *ctx.err << "\n" << prompt << std::flush;
    std::string line;
    if (!std::getline(std::cin, line)) return std::string();
    return line;
  };
  GrpcLinkOptions link_options;
  link_options.connect_timeout_s = o.connect_timeout_s;
  link_options.call_timeout_s = o.call_timeout_s;
  auto credentials = ResolveLinkCredentials(o.link);
  if (!credentials.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, credentials.error());
    return;
  }
  link_options.credentials = *credentials;
  const LinkFactory connect = [link_options](const std::string& address) {
    return ConnectGrpc(address, link_options);
  };
  auto result = RunMission(*spec, options, connect);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (!result.ok()) {
    ctx.Fail(o.json, ExitCodeFor(result.error()), result.error());
    return;
  }
  if (o.json) {
    ctx.EmitJson({{"summary", SummaryJson(*result)}});
  } else {
    *ctx.out << FormatSummary(*result);
  }
  if (result->outcome != MissionOutcome::kGoalReached) {
    *ctx.err << "ground_app: mission failed: " << result->reason << "\n";
    ctx.exit_code = ExitCode::kFailure;
  }
}

}  // namespace

void AddMissionCommands(CLI::App& app, CommandContext& ctx) {
  auto* group = app.add_subcommand("mission", "run mission files against a rover server");
  group->require_subcommand(1);

  auto c = std::make_shared<MissionCheckOptions>();
  auto* check = group->add_subcommand("check", "validate a mission file (exit 2 naming the line)");
  check->add_option("file", c->file, "mission file (.yaml)")->required();
  check->add_flag("--json", c->json, "machine-readable output");
  check->callback([c, &ctx] { RunMissionCheck(*c, ctx); });

  auto r = std::make_shared<MissionRunCliOptions>();
  auto* run = group->add_subcommand(
      "run",
      "run (or resume) a mission: scan, mesh, localise, plan, approve, execute to the goals");
  run->add_option("file", r->file, "mission file (.yaml)")->required();
  run->add_option("--server", r->server, "rover server HOST:PORT (overrides the file's)");
  run->add_option("--archive", r->archive, "archive file (.db; overrides the file's)");
  run->add_option("--picture", r->picture, "traverse picture (.png; '-' for none)");
  run->add_flag("--json", r->json, "NDJSON events, then {\"summary\": ...}");
  run->add_option("--connect-timeout", r->connect_timeout_s,
                  "how long each connection attempt waits for the rover, s")
      ->check(CLI::PositiveNumber);
  run->add_option("--call-timeout", r->call_timeout_s, "deadline of each call, s")
      ->check(CLI::PositiveNumber);
  AddLinkCredentialOptions(run, r->link);
  run->callback([r, &ctx] { RunMissionRun(*r, ctx); });
}

}  // namespace terramesh::ground
