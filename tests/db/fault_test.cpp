// Reliability of the archive under faults (docs/archive.md, "Faults"): a writer process killed
// with SIGKILL at random moments leaves an archive that passes PRAGMA integrity_check and holds
// every row whose commit it reported; a full disk (the OS refusing to grow the file, or SQLite's
// page limit) and a write-protected file are clear errors that lose nothing already stored.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "db/archive.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::db {
namespace {

std::string Writer() { return (test::BinDir() / "db_fault_writer").string(); }

uint64_t Fnv1a(const void* data, size_t n, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

uint64_t HashPoints(const std::vector<Eigen::Vector3d>& points, uint64_t h) {
  for (const auto& p : points) h = Fnv1a(p.data(), 3 * sizeof(double), h);
  return h;
}

// What the writer reported as committed.
struct Reported {
  int64_t mission_id = -1;
  std::vector<std::string> lines;
  std::string error;  // the writer's "error ..." line, if any
};

// One line of the writer's report; returns whether it was a committed row.
bool Take(const std::string& line, Reported& out) {
  if (line.rfind("mission ", 0) == 0) {
    out.mission_id = std::stoll(line.substr(8));
    return false;
  }
  if (line.rfind("error ", 0) == 0) {
    out.error = line.substr(6);
    return false;
  }
  out.lines.push_back(line);
  return true;
}

void Collect(test::ChildProcess& child, Reported& out) {
  while (auto line = child.ReadLine(10.0)) Take(*line, out);
}

// Every reported row is in the archive, with the content the writer reported.
void ExpectHolds(Archive& archive, int64_t mission_id, const std::vector<std::string>& lines) {
  std::map<int64_t, std::string> events;
  bool events_loaded = false;
  for (const std::string& line : lines) {
    std::istringstream in(line);
    std::string kind;
    in >> kind;
    if (kind == "scan") {
      int64_t id = 0, points = 0;
      uint64_t hash = 0;
      in >> id >> points >> hash;
      auto scan = archive.LoadScan(id);
      ASSERT_TRUE(scan.ok()) << line << ": " << scan.error().ToString();
      ASSERT_EQ(static_cast<int64_t>(scan->size()), points) << line;
      ASSERT_EQ(HashPoints(scan->points_scanner, 14695981039346656037ull), hash) << line;
    } else if (kind == "telemetry") {
      int64_t first = 0, count = 0;
      in >> first >> count;
      auto samples = archive.TelemetryBetween(mission_id, FromUnixNanos(first),
                                              FromUnixNanos(first + (count - 1) * 10'000'000));
      ASSERT_TRUE(samples.ok()) << samples.error().ToString();
      ASSERT_EQ(static_cast<int64_t>(samples->size()), count) << line;
      for (int64_t k = 0; k < count; ++k) {
        ASSERT_EQ((*samples)[static_cast<size_t>(k)].speed_mps, static_cast<double>(k) * 1e-3)
            << line;
      }
    } else if (kind == "event") {
      int64_t id = 0;
      std::string message;
      in >> id >> message;
      if (!events_loaded) {
        auto all = archive.ListEvents(mission_id);
        ASSERT_TRUE(all.ok());
        for (const auto& e : *all) events[e.id] = e.message;
        events_loaded = true;
      }
      ASSERT_EQ(events.count(id), 1u) << line;
      ASSERT_EQ(events[id], message) << line;
    } else if (kind == "plan") {
      int64_t id = 0;
      size_t segments = 0;
      uint64_t hash = 0;
      in >> id >> segments >> hash;
      auto plan = archive.GetPlan(id);
      ASSERT_TRUE(plan.ok()) << line << ": " << plan.error().ToString();
      ASSERT_EQ(plan->segments.size(), segments) << line;
      uint64_t h = 14695981039346656037ull;
      for (const auto& s : plan->segments) h = HashPoints(s.waypoints_map, h);
      ASSERT_EQ(h, hash) << line;
    } else if (kind == "mesh") {
      int64_t id = 0;
      size_t faces = 0;
      uint64_t hash = 0;
      in >> id >> faces >> hash;
      auto mesh = archive.LoadMesh(id);
      ASSERT_TRUE(mesh.ok()) << line << ": " << mesh.error().ToString();
      ASSERT_EQ(mesh->mesh.faces.size(), faces) << line;
      ASSERT_EQ(HashPoints(mesh->mesh.vertices, 14695981039346656037ull), hash) << line;
    } else {
      FAIL() << "unexpected line from the writer: " << line;
    }
  }
}

TEST(ArchiveFaultTest, SigkillAtRandomMomentsLosesNoReportedRow) {
  const auto dir = test::TempDir("fault_kill");
  const std::string path = (dir / "killed.db").string();
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> delay_ms(0, 150);
  constexpr int kTrials = 100;
  std::vector<std::string> all_lines;
  int64_t mission_id = -1;
  int killed_before_mission = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    test::ChildProcess writer;
    std::string error;
    ASSERT_TRUE(writer.Start({Writer(), path, std::to_string(1000 + trial)},
                             (dir / "writer.err").string(), &error))
        << error;
    Reported reported;
    // Even trials: killed at a random moment after the start (perhaps before the archive is
    // open). Odd trials: killed at a random moment after the writer reported its first committed
    // row, whatever the machine's load, so rows are always at stake.
    if (trial % 2 == 1) {
      while (auto line = writer.ReadLine(60.0)) {
        if (Take(*line, reported)) break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    writer.Signal(SIGKILL);
    Collect(writer, reported);
    EXPECT_EQ(writer.Wait(10.0), 128 + SIGKILL) << "trial " << trial;
    ASSERT_TRUE(reported.error.empty()) << "trial " << trial << ": " << reported.error;
    if (reported.mission_id < 0) ++killed_before_mission;
    if (reported.mission_id >= 0) {
      if (mission_id >= 0) {
        ASSERT_EQ(reported.mission_id, mission_id);
      }
      mission_id = reported.mission_id;
    }
    // The archive opens (quick_check), passes the full integrity check, and holds this trial's
    // reported rows.
    auto archive = Archive::Open(path);
    ASSERT_TRUE(archive.ok()) << "trial " << trial << ": " << archive.error().ToString();
    ASSERT_TRUE(archive->IntegrityCheck().ok()) << "trial " << trial;
    ExpectHolds(*archive, mission_id, reported.lines);
    if (HasFatalFailure()) return;
    all_lines.insert(all_lines.end(), reported.lines.begin(), reported.lines.end());
  }
  // At the end, every row reported in every trial is still there.
  auto archive = Archive::Open(path);
  ASSERT_TRUE(archive.ok()) << archive.error().ToString();
  ASSERT_TRUE(archive->IntegrityCheck().ok());
  ExpectHolds(*archive, mission_id, all_lines);
  // The trials were not vacuous: every odd trial had rows committed before the kill.
  EXPECT_GE(all_lines.size(), static_cast<size_t>(kTrials / 2));
  EXPECT_LE(killed_before_mission, kTrials / 2);
  std::printf("%d trials: %zu reported rows, %d killed before reporting the mission\n", kTrials,
              all_lines.size(), killed_before_mission);
  RecordProperty("reported_rows", static_cast<int>(all_lines.size()));
}

// The writer against a limit it reaches: it must stop with a clear error; the archive must open
// and hold every row reported before the failure.
void RunUntilFull(const std::vector<std::string>& limit_flags, const std::string& name,
                  std::string* message) {
  const auto dir = test::TempDir(name);
  const std::string path = (dir / "full.db").string();
  test::ChildProcess writer;
  std::string error;
  std::vector<std::string> argv = {Writer(), path, "7"};
  argv.insert(argv.end(), limit_flags.begin(), limit_flags.end());
  ASSERT_TRUE(writer.Start(argv, (dir / "writer.err").string(), &error)) << error;
  Reported reported;
  Collect(writer, reported);
  ASSERT_EQ(writer.Wait(60.0), 3) << "the writer must stop with an error, not crash";
  ASSERT_FALSE(reported.error.empty());
  ASSERT_GT(reported.lines.size(), 5u) << "rows before the limit was hit";
  *message = reported.error;
  EXPECT_NE(message->find("archive " + path), std::string::npos) << *message;
  auto archive = Archive::Open(path);
  ASSERT_TRUE(archive.ok()) << archive.error().ToString();
  ASSERT_TRUE(archive->IntegrityCheck().ok());
  ExpectHolds(*archive, reported.mission_id, reported.lines);
  // Once there is room again, writing goes on.
  EventRecord e;
  e.mission_id = reported.mission_id;
  e.kind = "room";
  e.message = "again";
  EXPECT_TRUE(archive->AddEvent(e).ok());
}

TEST(ArchiveFaultTest, FullDiskIsAClearErrorAndLosesNothing) {
  // The OS refuses to grow any file past 3 MiB (RLIMIT_FSIZE: what a full disk does to a write).
  std::string message;
  RunUntilFull({"--max-file-bytes", std::to_string(3 << 20)}, "fault_fsize", &message);
  if (HasFatalFailure()) return;
  EXPECT_TRUE(message.find("disk I/O error") != std::string::npos ||
              message.find("database or disk is full") != std::string::npos)
      << message;
  EXPECT_NE(message.find("nothing of this write was stored"), std::string::npos) << message;
}

TEST(ArchiveFaultTest, ArchiveSizeLimitIsAClearErrorAndLosesNothing) {
  // SQLite's own limit on the database size: 700 pages of 4 KiB.
  std::string message;
  RunUntilFull({"--max-page-count", "700"}, "fault_pages", &message);
  if (HasFatalFailure()) return;
  EXPECT_NE(message.find("database or disk is full"), std::string::npos) << message;
  EXPECT_NE(message.find("the disk is full or the archive reached its size limit"),
            std::string::npos)
      << message;
}

// Runs `body` as a user without write permission on `path` (root bypasses file modes: the child
// drops to nobody). Returns body's exit code.
template <class F>
int AsUserWithoutWriteAccess(F&& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(90);
    _exit(body());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

TEST(ArchiveFaultTest, WriteProtectedFileIsRefusedForWritingAndBrowsable) {
  const auto dir = test::TempDir("fault_read_only");
  const std::string path = (dir / "locked.db").string();
  {
    auto archive = Archive::Open(path);
    ASSERT_TRUE(archive.ok());
    MissionRecord m;
    m.name = "locked";
    m.file_hash = "h";
    ASSERT_TRUE(archive->AddMission(m).ok());
  }
  ASSERT_EQ(chmod(path.c_str(), 0444), 0);
  ASSERT_EQ(chmod(dir.c_str(), 0555), 0);  // no -wal / -shm files can be created either
  const std::string report =
      (std::filesystem::temp_directory_path() / ("terramesh_ro_report_" + std::to_string(getpid())))
          .string();
  const int code = AsUserWithoutWriteAccess([&]() -> int {
    FILE* out = std::fopen(report.c_str(), "w");
    if (out == nullptr) return 91;
    auto writable = Archive::Open(path);
    std::fprintf(out, "%s\n",
                 writable.ok() ? "opened writable" : writable.error().ToString().c_str());
    ArchiveOptions read_only;
    read_only.read_only = true;
    auto browse = Archive::Open(path, read_only);
    if (browse.ok()) {
      auto missions = browse->ListMissions();
      std::fprintf(out, "%s\n",
                   missions.ok() ? ("missions " + std::to_string(missions->size())).c_str()
                                 : missions.error().ToString().c_str());
    } else {
      std::fprintf(out, "%s\n", browse.error().ToString().c_str());
    }
    std::fclose(out);
    return 0;
  });
  chmod(dir.c_str(), 0755);
  ASSERT_EQ(code, 0);
  const std::string text = test::ReadFile(report);
  std::filesystem::remove(report);
  std::istringstream lines(text);
  std::string writable, browse;
  std::getline(lines, writable);
  std::getline(lines, browse);
  EXPECT_NE(writable.find("failed_precondition"), std::string::npos) << writable;
  EXPECT_NE(writable.find("the file is read-only"), std::string::npos) << writable;
  EXPECT_NE(writable.find(path), std::string::npos) << writable;
  EXPECT_EQ(browse, "missions 1");
  // Nothing was changed: the owner still sees the one mission.
  chmod(path.c_str(), 0644);
  auto archive = Archive::Open(path);
  ASSERT_TRUE(archive.ok());
  EXPECT_EQ(archive->ListMissions()->size(), 1u);
}

}  // namespace
}  // namespace terramesh::db
