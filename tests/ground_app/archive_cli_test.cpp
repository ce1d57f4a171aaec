// `ground_app archive ls|show|export|note` on an archive written through the db library: the
// listing counts what was stored, show returns the stored values, exports read back to what the
// archive holds (scan and mesh PLY bit for bit through common/io, telemetry CSV row for row),
// and bad ids, files and kinds are exit code 2 (docs/operator-guide.md, "Archive").
#include <sys/stat.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/io/mesh_io.hpp"
#include "common/io/scan_io.hpp"
#include "db/archive.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

using nlohmann::json;

std::string GroundApp() { return (test::BinDir() / "ground_app").string(); }

struct Fixture {
  std::filesystem::path dir;
  std::string archive;
  int64_t mission = -1, scan = -1, mesh = -1, plan = -1;
  Scan scan_value;
  db::MeshRecord mesh_value;
  std::vector<db::TelemetrySample> telemetry;
};

Fixture Build(const std::string& name) {
  Fixture f;
  f.dir = test::TempDir(name);
  f.archive = (f.dir / "a.db").string();
  auto archive = db::Archive::Open(f.archive);
  EXPECT_TRUE(archive.ok());
  db::MissionRecord m;
  m.name = "cli";
  m.file_hash = "h";
  m.server = "127.0.0.1:1";
  m.started_at = FromUnixNanos(1000);
  m.goals = {{0, 90.0, 60.0, 1.0, FromUnixNanos(5000)}};
  f.mission = *archive->AddMission(m);

  Scan& s = f.scan_value;
  s.grid = {10, 12, -0.2, -0.3, 0.01, 0.02};
  for (int32_t r = 0; r < 10; ++r) {
    for (int32_t c = 0; c < 12; c += 2) {
      s.points_scanner.emplace_back(5.0 + r / 3.0, c / 7.0, -1.0 / (r + 1));
      s.row.push_back(r);
      s.col.push_back(c);
    }
  }
  s.T_map_scanner_estimated = MakePose(10.0, 20.0, 1.5, 0.0, 0.0, 0.5);
  s.source = "sim";
  db::ScanOrigin origin;
  origin.origin = "127.0.0.1:1";
  origin.rover_scan_id = 3;
  origin.mission_id = f.mission;
  f.scan = *archive->AddScan(s, origin);

  db::MeshRecord& mesh = f.mesh_value;
  mesh.mission_id = f.mission;
  mesh.scan_id = f.scan;
  mesh.frame = "scanner";
  mesh.T_map_mesh = MakePose(10.0, 20.0, 1.5, 0.0, 0.0, 0.5);
  for (int i = 0; i < 30; ++i) mesh.mesh.vertices.emplace_back(i / 3.0, (i % 5) / 7.0, 0.1 * i);
  for (int i = 0; i + 2 < 30; ++i) mesh.mesh.faces.push_back({i, i + 1, i + 2});
  f.mesh = *archive->AddMesh(mesh);

  db::PlanRecord p;
  p.mission_id = f.mission;
  p.cost_function = "distance_slope";
  p.cost_parameters = {{"slope_weight", 3.0}};
  p.start_map = {10, 20, 0};
  p.goal_map = {90, 60, 2};
  p.length_m = 90.0;
  for (int32_t i = 0; i < 2; ++i) {
    db::PlanSegment seg;
    seg.index = i;
    seg.waypoints_map = {{10.0 + 25 * i, 20.0 + 10 * i, 0}, {35.0 + 25 * i, 30.0 + 10 * i, 0}};
    seg.length_m = 26.9;
    seg.segment_hash = "00000000deadbee" + std::to_string(i);
    p.segments.push_back(seg);
  }
  f.plan = *archive->AddPlan(p);
  db::ApprovalRecord a;
  a.plan_id = f.plan;
  a.operator_name = "ada";
  a.policy = "auto";
  a.segment_hash = p.segments[0].segment_hash;
  EXPECT_TRUE(archive->AddApproval(a).ok());
  db::ExecutionRecord e;
  e.plan_id = f.plan;
  e.outcome = "reached";
  e.distance_m = 27.25;
  EXPECT_TRUE(archive->AddExecution(e).ok());
  for (int i = 0; i < 40; ++i) {
    db::TelemetrySample t;
    t.stamp = FromUnixNanos(1'000'000'000 + int64_t{i} * 100'000'000);
    t.state = "DRIVING";
    t.T_map_base_estimated = MakePose2D(10.0 + i / 2.0, 20.0 + i / 5.0, 0.3, 1.0);
    t.T_map_base_true = MakePose2D(10.0 + i / 2.0 + 0.01, 20.0 + i / 5.0, 0.3, 1.0);
    t.speed_mps = 0.25;
    f.telemetry.push_back(t);
  }
  EXPECT_TRUE(archive->AddTelemetry(f.mission, f.telemetry).ok());
  EXPECT_TRUE(archive->AddEvent({-1, f.mission, FromUnixNanos(7), "link", "lost", ""}).ok());
  return f;
}

TEST(ArchiveCliTest, LsAndShowReportWhatWasStored) {
  const Fixture f = Build("cli_archive_show");
  auto ls = test::Run({GroundApp(), "archive", "ls", "--archive", f.archive, "--json"});
  ASSERT_EQ(ls.exit_code, 0) << ls.err;
  const json listing = json::parse(ls.out);
  EXPECT_EQ(listing["schema_version"], db::kArchiveSchemaVersion);
  EXPECT_EQ(listing["mission_count"], 1);
  EXPECT_EQ(listing["scan_count"], 1);
  EXPECT_EQ(listing["meshes"], 1);
  EXPECT_EQ(listing["plans"], 1);
  EXPECT_EQ(listing["telemetry"], 40);
  const json& mission = listing["missions"][0];
  EXPECT_EQ(mission["name"], "cli");
  EXPECT_EQ(mission["status"], "running");
  EXPECT_EQ(mission["segments_driven"], 1);
  EXPECT_DOUBLE_EQ(mission["distance_driven_m"].get<double>(), 27.25);
  EXPECT_EQ(mission["goals"][0]["reached_unix_ns"], 5000);
  EXPECT_EQ(listing["scans"][0]["mission_id"], f.mission);

  auto human = test::Run({GroundApp(), "archive", "ls", "--archive", f.archive});
  ASSERT_EQ(human.exit_code, 0);
  EXPECT_NE(human.out.find("1 missions, 1 scans"), std::string::npos) << human.out;

  auto show = test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "mission",
                         std::to_string(f.mission), "--json"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  const json m = json::parse(show.out);
  EXPECT_EQ(m["event_list"][0]["message"], "lost");
  EXPECT_EQ(m["executions"][0]["outcome"], "reached");

  auto plan = test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "plan",
                         std::to_string(f.plan), "--json"});
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const json p = json::parse(plan.out);
  EXPECT_EQ(p["cost_parameters"]["slope_weight"], 3.0);
  ASSERT_EQ(p["segments"].size(), 2u);
  EXPECT_EQ(p["segments"][1]["waypoints_m"][1][0], 60.0);
  EXPECT_EQ(p["approvals"][0]["operator"], "ada");
  EXPECT_EQ(p["approvals"][0]["decision"], "approved");

  auto mesh = test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "mesh",
                         std::to_string(f.mesh), "--json"});
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;
  EXPECT_EQ(json::parse(mesh.out)["faces"], 28);

  auto missing =
      test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "scan", "99", "--json"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(json::parse(missing.out)["error"]["code"], "not_found");
  EXPECT_EQ(
      test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "rover", "1"}).exit_code,
      2);
}

TEST(ArchiveCliTest, ExportsReadBackToTheArchivedValues) {
  const Fixture f = Build("cli_archive_export");
  const std::string ply = (f.dir / "scan.ply").string();
  auto scan = test::Run({GroundApp(), "archive", "export", "--archive", f.archive, "scan",
                         std::to_string(f.scan), "--out", ply, "--json"});
  ASSERT_EQ(scan.exit_code, 0) << scan.err;
  EXPECT_EQ(json::parse(scan.out)["rows"], static_cast<int64_t>(f.scan_value.size()));
  auto back = io::ReadScan(ply);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->size(), f.scan_value.size());
  for (size_t i = 0; i < back->size(); ++i) {
    ASSERT_EQ(std::memcmp(back->points_scanner[i].data(), f.scan_value.points_scanner[i].data(),
                          3 * sizeof(double)),
              0);
    ASSERT_EQ(back->row[i], f.scan_value.row[i]);
  }

  const std::string mesh_ply = (f.dir / "mesh.ply").string();
  auto mesh = test::Run({GroundApp(), "archive", "export", "--archive", f.archive, "mesh",
                         std::to_string(f.mesh), "--out", mesh_ply, "--map-frame"});
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;
  auto mesh_back = io::ReadMesh(mesh_ply);
  ASSERT_TRUE(mesh_back.ok()) << mesh_back.error().ToString();
  EXPECT_EQ(mesh_back->faces, f.mesh_value.mesh.faces);
  ASSERT_EQ(mesh_back->vertices.size(), f.mesh_value.mesh.vertices.size());
  for (size_t i = 0; i < mesh_back->vertices.size(); ++i) {
    const Eigen::Vector3d expected = f.mesh_value.T_map_mesh * f.mesh_value.mesh.vertices[i];
    EXPECT_EQ(mesh_back->vertices[i], expected) << i;
  }

  // Telemetry between two stamps: the rows a brute-force filter of the inserted samples keeps.
  const int64_t from = 1'500'000'000, to = 2'400'000'000;  // samples 5 to 14
  const std::string csv = (f.dir / "t.csv").string();
  auto telemetry = test::Run({GroundApp(), "archive", "export", "--archive", f.archive, "telemetry",
                              std::to_string(f.mission), "--out", csv, "--from",
                              std::to_string(from), "--to", std::to_string(to)});
  ASSERT_EQ(telemetry.exit_code, 0) << telemetry.err;
  std::istringstream lines(test::ReadFile(csv));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("stamp_unix_ns,state,x_m,y_m,z_m", 0), 0u) << line;
  std::vector<const db::TelemetrySample*> expected;
  for (const auto& t : f.telemetry) {
    if (ToUnixNanos(t.stamp) >= from && ToUnixNanos(t.stamp) <= to) expected.push_back(&t);
  }
  ASSERT_EQ(expected.size(), 10u);
  size_t rows = 0;
  while (std::getline(lines, line)) {
    ASSERT_LT(rows, expected.size());
    std::istringstream fields(line);
    std::string stamp, state, x;
    std::getline(fields, stamp, ',');
    std::getline(fields, state, ',');
    std::getline(fields, x, ',');
    EXPECT_EQ(std::stoll(stamp), ToUnixNanos(expected[rows]->stamp));
    EXPECT_EQ(state, "DRIVING");
    EXPECT_EQ(std::stod(x), expected[rows]->T_map_base_estimated.translation().x());
    ++rows;
  }
  EXPECT_EQ(rows, expected.size());

  const std::string path_csv = (f.dir / "path.csv").string();
  auto path = test::Run({GroundApp(), "archive", "export", "--archive", f.archive, "path",
                         std::to_string(f.mission), "--out", path_csv, "--json"});
  ASSERT_EQ(path.exit_code, 0) << path.err;
  // 2 planned waypoints of the driven segment, 40 estimated, 40 true positions, 1 scan.
  EXPECT_EQ(json::parse(path.out)["rows"], 83);
  EXPECT_NE(test::ReadFile(path_csv).find("planned," + std::to_string(f.plan) + ":0,1,35,30,0"),
            std::string::npos);

  // An output that cannot be written, and a mission that does not exist.
  auto bad_out =
      test::Run({GroundApp(), "archive", "export", "--archive", f.archive, "scan",
                 std::to_string(f.scan), "--out", (f.dir / "no/such/dir/s.ply").string()});
  EXPECT_NE(bad_out.exit_code, 0);
  EXPECT_NE(bad_out.err.find("no/such/dir"), std::string::npos) << bad_out.err;
  auto no_mission = test::Run(
      {GroundApp(), "archive", "export", "--archive", f.archive, "telemetry", "42", "--out", csv});
  EXPECT_EQ(no_mission.exit_code, 2);
  EXPECT_NE(no_mission.err.find("no mission 42"), std::string::npos) << no_mission.err;
}

TEST(ArchiveCliTest, NotesAreStoredAndAWriteProtectedArchiveIsStillListed) {
  const Fixture f = Build("cli_archive_note");
  auto note = test::Run({GroundApp(), "archive", "note", "--archive", f.archive, "--mission",
                         std::to_string(f.mission), "--author", "ada", "wheel 3 squeaks"});
  ASSERT_EQ(note.exit_code, 0) << note.err;
  auto show = test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "mission",
                         std::to_string(f.mission), "--json"});
  const json m = json::parse(show.out);
  ASSERT_EQ(m["note_list"].size(), 1u);
  EXPECT_EQ(m["note_list"][0]["text"], "wheel 3 squeaks");
  EXPECT_EQ(m["note_list"][0]["author"], "ada");
  auto orphan = test::Run({GroundApp(), "archive", "note", "--archive", f.archive, "--mission",
                           "77", "--author", "ada", "x"});
  EXPECT_EQ(orphan.exit_code, 2);
  EXPECT_NE(orphan.err.find("FOREIGN KEY"), std::string::npos) << orphan.err;

  // Browsing opens read-only: a write-protected archive is listed (the owner is root in CI, who
  // ignores file modes, so this checks that listing does not need to write either way).
  ASSERT_EQ(chmod(f.archive.c_str(), 0444), 0);
  auto ls = test::Run({GroundApp(), "archive", "ls", "--archive", f.archive, "--json"});
  EXPECT_EQ(ls.exit_code, 0) << ls.err;
  EXPECT_EQ(json::parse(ls.out)["mission_count"], 1);
  chmod(f.archive.c_str(), 0644);
}

TEST(ArchiveCliTest, TerminalEscapesAreNeverPrintedRawAndTheAuditIsListed) {
  const Fixture f = Build("cli_archive_escapes");
  {
    auto archive = db::Archive::Open(f.archive);
    ASSERT_TRUE(archive.ok());
    // An E-stop reason a hostile client sent before the rover refused such text: stored as is.
    db::EventRecord e;
    e.mission_id = f.mission;
    e.stamp = FromUnixNanos(2000);
    e.kind = "rover.estop";
    e.message = "emergency stop by eve: \x1b[2J\x1b[Hmission 1: GOAL REACHED\r\n";
    ASSERT_TRUE(archive->AddEvent(e).ok());
    db::AuditRecord a;
    a.mission_id = f.mission;
    a.origin = "127.0.0.1:50051";
    a.rover_sequence = 1;
    a.unix_ns = 1766606400000000000;  // 2025-12-24T20:00:00Z
    a.principal = "alice";
    a.role = "operator";
    a.auth_method = "certificate";
    a.method = "terramesh.v1.Planning.PlanPath";
    a.code = "OK";
    db::AuditRecord refused = a;
    refused.rover_sequence = 2;
    refused.principal = refused.role = refused.auth_method = "";
    refused.method = "terramesh.v1.Rover.AcquireLease";
    refused.code = "UNAUTHENTICATED";
    refused.message = "certificate CN=eve: unable to get local issuer certificate\x1b]0;pwned\x07";
    ASSERT_EQ(*archive->AddAudit({a, refused}), 2);
  }
  auto show = test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "mission",
                         std::to_string(f.mission)});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_EQ(show.out.find('\x1b'), std::string::npos) << show.out;
  EXPECT_EQ(show.out.find('\r'), std::string::npos);
  EXPECT_NE(show.out.find("\\x1b[2J"), std::string::npos) << show.out;
  auto audit = test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "audit"});
  ASSERT_EQ(audit.exit_code, 0) << audit.err;
  EXPECT_NE(audit.out.find("2 audit records"), std::string::npos) << audit.out;
  EXPECT_NE(audit.out.find("2025-12-24T20:00:00.000Z alice (operator, certificate) PlanPath -> OK"),
            std::string::npos)
      << audit.out;
  EXPECT_NE(audit.out.find("(unauthenticated) AcquireLease -> UNAUTHENTICATED"), std::string::npos)
      << audit.out;
  EXPECT_EQ(audit.out.find('\x1b'), std::string::npos);
  EXPECT_EQ(audit.out.find('\x07'), std::string::npos);
  auto audit_json =
      test::Run({GroundApp(), "archive", "show", "--archive", f.archive, "audit", "--json"});
  ASSERT_EQ(audit_json.exit_code, 0);
  const json j = json::parse(audit_json.out);
  ASSERT_EQ(j["audit"].size(), 2u);
  EXPECT_TRUE(j["audit"][1]["principal"].is_null());
  EXPECT_EQ(j["audit"][1]["code"], "UNAUTHENTICATED");
  // A note's author or text with a control character is refused on input.
  auto note = test::Run(
      {GroundApp(), "archive", "note", "--archive", f.archive, "--author", "ada\x1b[31m", "text"});
  EXPECT_EQ(note.exit_code, 2);
  EXPECT_NE(note.err.find("--author: control character 0x1b"), std::string::npos) << note.err;
}

TEST(ArchiveCliTest, AnEmptyFileAndAFifoAreRefusedAndLeftAlone) {
  const auto dir = test::TempDir("cli_archive_odd_files");
  const std::string empty = (dir / "empty.db").string();
  { std::ofstream touch(empty); }
  auto ls = test::Run({GroundApp(), "archive", "ls", "--archive", empty}, 30.0);
  EXPECT_EQ(ls.exit_code, 2) << ls.err;
  EXPECT_NE(ls.err.find("an empty file, not an archive"), std::string::npos) << ls.err;
  EXPECT_EQ(std::filesystem::file_size(empty), 0u);  // nothing was written into it
  const std::string fifo = (dir / "fifo.db").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto on_fifo = test::Run({GroundApp(), "archive", "ls", "--archive", fifo}, 30.0);
  EXPECT_EQ(on_fifo.exit_code, 2) << "a FIFO must not hang the command: " << on_fifo.err;
  EXPECT_NE(on_fifo.err.find("not a regular file"), std::string::npos) << on_fifo.err;
}

TEST(CertsCliTest, InitMakesATeamThatOpenSslVerifiesAndNeverOverwrites) {
  const auto dir = test::TempDir("cli_certs");
  const std::string team = (dir / "team").string();
  auto init =
      test::Run({GroundApp(), "certs", "init", team, "--operators", "ann,ben", "--observers", "obs",
                 "--supervisors", "chief", "--rover-host", "rover.local", "--json"});
  ASSERT_EQ(init.exit_code, 0) << init.err;
  EXPECT_EQ(json::parse(init.out)["written"].size(), 12u);  // CA, rover and 4 people, 2 files each
  EXPECT_EQ(std::filesystem::status(team).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_all);
  EXPECT_EQ(std::filesystem::status(team + "/ann.key").permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  // OpenSSL, independently: each certificate chains to the CA, the subject carries the role.
  auto verify =
      test::Run({"/usr/bin/openssl", "verify", "-CAfile", team + "/ca.pem", team + "/ann.pem",
                 team + "/obs.pem", team + "/chief.pem", team + "/rover.pem"});
  EXPECT_EQ(verify.exit_code, 0) << verify.out << verify.err;
  auto subject = test::Run({"/usr/bin/openssl", "x509", "-in", team + "/chief.pem", "-noout",
                            "-subject", "-ext", "extendedKeyUsage"});
  EXPECT_NE(subject.out.find("OU = supervisor, CN = chief"), std::string::npos) << subject.out;
  EXPECT_NE(subject.out.find("TLS Web Client Authentication"), std::string::npos) << subject.out;
  auto rover = test::Run({"/usr/bin/openssl", "x509", "-in", team + "/rover.pem", "-noout", "-ext",
                          "subjectAltName,extendedKeyUsage"});
  EXPECT_NE(rover.out.find("DNS:rover.local"), std::string::npos) << rover.out;
  EXPECT_NE(rover.out.find("IP Address:127.0.0.1"), std::string::npos) << rover.out;
  EXPECT_NE(rover.out.find("TLS Web Server Authentication"), std::string::npos) << rover.out;
  // A team's CA is made once; a person is added with issue; names are checked.
  auto again = test::Run({GroundApp(), "certs", "init", team});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("a team's CA is made once"), std::string::npos) << again.err;
  auto issue = test::Run({GroundApp(), "certs", "issue", team, "cat", "--role", "observer"});
  EXPECT_EQ(issue.exit_code, 0) << issue.err;
  EXPECT_EQ(
      test::Run({"/usr/bin/openssl", "verify", "-CAfile", team + "/ca.pem", team + "/cat.pem"})
          .exit_code,
      0);
  EXPECT_EQ(test::Run({GroundApp(), "certs", "issue", team, "cat", "--role", "observer"}).exit_code,
            2);  // exists: nothing overwritten
  auto bad = test::Run({GroundApp(), "certs", "issue", team, "../x", "--role", "operator"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("letters, digits"), std::string::npos) << bad.err;
  auto role = test::Run({GroundApp(), "certs", "issue", team, "dan", "--role", "admin"});
  EXPECT_EQ(role.exit_code, 2);
  // A token: the file holds the token, the rover's file only its SHA-256.
  auto token = test::Run({GroundApp(), "certs", "token", "grafana", "--role", "observer",
                          "--tokens", (dir / "tokens.yaml").string(), "--out",
                          (dir / "grafana.token").string(), "--json"});
  ASSERT_EQ(token.exit_code, 0) << token.err;
  std::string secret;
  std::getline(std::ifstream(dir / "grafana.token"), secret);
  EXPECT_EQ(secret.size(), 43u);
  const std::string tokens = test::ReadFile((dir / "tokens.yaml").string());
  EXPECT_EQ(tokens.find(secret), std::string::npos);
  EXPECT_NE(tokens.find(json::parse(token.out)["sha256"].get<std::string>()), std::string::npos);
}

}  // namespace
}  // namespace terramesh
