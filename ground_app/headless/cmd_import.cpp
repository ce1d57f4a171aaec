// `ground_app import bag`: a robot's ROS 1 / ROS 2 bag into the archive as a mission of kind
// "imported" (docs/operator-guide.md, "Robot logs"; docs/io.md).
//   import bag FILE --robot ROBOT.yaml --archive A.db [--topic ROLE=/name]... [--name NAME]
//              [--no-clouds] [--json]
#include <chrono>
#include <fstream>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "db/archive.hpp"
#include "ground_app/headless/commands.hpp"
#include "ground_app/headless/robot_inputs.hpp"
#include "ground_app/importer/bag_reader.hpp"

namespace terramesh::ground {
namespace {

struct ImportOptions {
  std::string bag;
  std::string robot;
  std::string archive;
  std::vector<std::string> topics;
  std::string name;
  bool no_clouds = false;
  bool json = false;
};

void RunImport(const ImportOptions& o, CommandContext& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  auto robot = LoadRobot(o.robot, o.topics);
  if (!robot.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, robot.error());
    return;
  }
  std::string robot_text;
  if (!o.robot.empty()) {
    std::ifstream in(o.robot);
    std::ostringstream s;
    s << in.rdbuf();
    robot_text = s.str();
  }
  ctx.Progress(o.json, 0.0, "reading");
  importer::BagReadOptions options;
  options.topics = robot->topics;
  options.read_clouds = !o.no_clouds;
  auto log = importer::ReadBag(o.bag, options);
  if (!log.ok()) {
    ctx.Fail(o.json, ExitCodeFor(log.error()), log.error());
    return;
  }
  const double read_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ctx.Progress(o.json, 0.6, "archiving");
  auto archive = db::Archive::Open(o.archive);
  if (!archive.ok()) {
    ctx.Fail(o.json, ExitCodeFor(archive.error()), archive.error());
    return;
  }
  db::ImportedLogInfo info;
  info.name = o.name.empty() ? log->source : o.name;
  std::error_code ec;
  info.source_bytes = static_cast<int64_t>(std::filesystem::file_size(o.bag, ec));
  if (ec) info.source_bytes = 0;
  info.robot_name = robot->name;
  info.robot_file = robot_text.empty() ? estimation::ToYaml(*robot) : robot_text;
  info.imported_at = Now();
  auto id = archive->AddImportedLog(info, *log);
  if (!id.ok()) {
    ctx.Fail(o.json, ExitCode::kFailure, id.error());
    return;
  }
  ctx.Progress(o.json, 1.0, "done");
  ctx.EndProgress(o.json);
  int64_t messages = 0, imported = 0, non_monotone = 0, bytes = 0;
  for (const LogTopic& t : log->topics) {
    messages += t.messages;
    imported += t.imported;
    non_monotone += t.non_monotone_stamps;
    bytes += t.bytes;
  }
  const double compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.json) {
    ctx.EmitJson({{"bag", o.bag},
                  {"format", log->format},
                  {"archive", o.archive},
                  {"mission_id", *id},
                  {"robot", robot->name},
                  {"messages", messages},
                  {"imported", imported},
                  {"non_monotone_stamps", non_monotone},
                  {"payload_bytes", bytes},
                  {"source_bytes", info.source_bytes},
                  {"topics", TopicsJson(*log)},
                  {"covariances", CovariancesJson(*log)},
                  {"streams",
                   {{"imu", log->imu.size()},
                    {"magnetometer", log->magnetometer.size()},
                    {"gps", log->gps.size()},
                    {"wheel_odometry", log->wheel_odometry.size()},
                    {"twist", log->twist.size()},
                    {"transforms", log->transforms.size()},
                    {"clouds", log->clouds.size()}}},
                  {"read_s", read_s},
                  {"compute_s", compute_s}});
    return;
  }
  std::ostream& out = *ctx.out;
  out << o.bag << " (" << log->format << "): " << messages << " messages in " << log->topics.size()
      << " topics, " << imported << " imported as mission " << *id << " of " << o.archive << "\n";
  for (const LogTopic& t : log->topics) {
    const double dur = static_cast<double>(t.last_stamp_ns - t.first_stamp_ns) * 1e-9;
    out << "  " << t.topic << " [" << t.message_type << "] role " << (t.role.empty() ? "-" : t.role)
        << ": " << t.messages << " messages, " << t.imported << " imported";
    if (t.imported > 1) {
      out << std::fixed << std::setprecision(2) << ", " << dur << " s, "
          << static_cast<double>(t.imported - 1) / dur << " Hz";
    }
    out << ", stamps " << (t.non_monotone_stamps == 0 ? "monotone" : "NOT monotone (");
    if (t.non_monotone_stamps != 0) out << t.non_monotone_stamps << " out of order)";
    out << ", frames";
    for (const std::string& f : t.frame_ids) out << " '" << f << "'";
    out << "\n";
  }
  out << "covariances kept (first message, diagonals): " << CovariancesJson(*log).dump() << "\n";
}

struct RobotCheckOptions {
  std::string file;
  bool json = false;
};

void RunRobotCheck(const RobotCheckOptions& o, CommandContext& ctx) {
  auto robot = LoadRobot(o.file, {});
  if (!robot.ok()) {
    ctx.Fail(o.json, ExitCode::kBadInput, robot.error());
    return;
  }
  if (o.json) {
    ctx.EmitJson({{"robot", o.file.empty() ? "(the defaults of a robot file)" : o.file},
                  {"name", robot->name},
                  {"yaml", estimation::ToYaml(*robot)}});
    return;
  }
  *ctx.out << "# " << (o.file.empty() ? "the defaults of a robot file" : o.file)
           << ": valid; every field as it will be used\n"
           << estimation::ToYaml(*robot);
}

}  // namespace

void AddImportCommands(CLI::App& app, CommandContext& ctx) {
  auto* robot_group = app.add_subcommand("robot", "robot files (docs/robots/README.md)");
  robot_group->require_subcommand(1);
  auto rc = std::make_shared<RobotCheckOptions>();
  auto* check = robot_group->add_subcommand(
      "check", "validate a robot file and print it with every default filled in");
  check->add_option("file", rc->file, "the robot file (none: the defaults of a robot file)")
      ->check(CLI::ExistingFile);
  check->add_flag("--json", rc->json, "the result as JSON");
  check->callback([rc, &ctx] { RunRobotCheck(*rc, ctx); });

  auto* group = app.add_subcommand("import", "import a robot's recorded log into the archive");
  group->require_subcommand(1);
  auto o = std::make_shared<ImportOptions>();
  auto* bag = group->add_subcommand(
      "bag", "a ROS 1 bag (.bag) or ROS 2 bag (.db3 or its folder) -> a mission of kind imported");
  bag->add_option("file", o->bag, "the bag")->required();
  bag->add_option("--robot", o->robot, "the robot file (docs/robots/*.yaml): topics and frames")
      ->check(CLI::ExistingFile);
  bag->add_option("--archive", o->archive, "archive file (.db)")->required();
  bag->add_option("--topic", o->topics, "ROLE=/topic, overriding the robot file (repeatable)");
  bag->add_option("--name", o->name, "the mission's name (default: the bag's file name)");
  bag->add_flag("--no-clouds", o->no_clouds, "count PointCloud2 topics but do not store them");
  bag->add_flag("--json", o->json, "NDJSON progress events, then the result");
  bag->callback([o, &ctx] { RunImport(*o, ctx); });
}

}  // namespace terramesh::ground
