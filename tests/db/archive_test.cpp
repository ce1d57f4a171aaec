// The archive: round trips bit for bit, migrations from an older schema, refusal of foreign,
// damaged and newer files, RAII transactions (docs/archive.md).
#include "db/archive.hpp"

#include <sqlite3.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "tests/support/test_data.hpp"

namespace terramesh::db {
namespace {

// A scan with a random subset of the cells of a rows x cols grid, random xyz, and the optional
// properties when asked for.
Scan RandomScan(uint32_t seed, int32_t rows, int32_t cols, bool optional_fields) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::bernoulli_distribution keep(0.7);
  Scan scan;
  scan.stamp = FromUnixNanos(1'700'000'000'123'456'789 + seed);
  scan.grid = {rows, cols, -0.349, -0.611, 0.00453785605, 0.00453785605};
  for (int32_t r = 0; r < rows; ++r) {
    for (int32_t c = 0; c < cols; ++c) {
      if (!keep(rng)) continue;
      scan.points_scanner.emplace_back(u(rng), u(rng), u(rng));
      scan.row.push_back(r);
      scan.col.push_back(c);
      if (optional_fields) {
        scan.intensity.push_back(static_cast<float>(u(rng)));
        scan.time_offset_s.push_back(u(rng) + 50.0);
      }
    }
  }
  scan.T_map_scanner_estimated = MakePose(u(rng), u(rng), u(rng), 0.1, -0.2, 2.9);
  if (optional_fields) scan.T_map_scanner_true = MakePose(u(rng), u(rng), 1.5, 0.01, 0.2, -1.0);
  scan.acquisition_duration_s = static_cast<double>(scan.size()) / 2000.0;
  scan.source = "sim";
  return scan;
}

ScanOrigin Origin(std::string origin, int64_t rover_scan_id) {
  ScanOrigin o;
  o.origin = std::move(origin);
  o.rover_scan_id = rover_scan_id;
  return o;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectIdentical(const Scan& a, const Scan& b) {
  EXPECT_EQ(ToUnixNanos(a.stamp), ToUnixNanos(b.stamp));
  EXPECT_EQ(a.grid.rows, b.grid.rows);
  EXPECT_EQ(a.grid.cols, b.grid.cols);
  EXPECT_TRUE(SameBits(a.grid.azimuth_min_rad, b.grid.azimuth_min_rad));
  EXPECT_TRUE(SameBits(a.grid.elevation_min_rad, b.grid.elevation_min_rad));
  EXPECT_TRUE(SameBits(a.grid.azimuth_step_rad, b.grid.azimuth_step_rad));
  EXPECT_TRUE(SameBits(a.grid.elevation_step_rad, b.grid.elevation_step_rad));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(SameBits(a.points_scanner[i][k], b.points_scanner[i][k])) << "point " << i;
    }
    ASSERT_EQ(a.row[i], b.row[i]);
    ASSERT_EQ(a.col[i], b.col[i]);
  }
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.time_offset_s, b.time_offset_s);
  ASSERT_EQ(a.T_map_scanner_true.has_value(), b.T_map_scanner_true.has_value());
  if (a.T_map_scanner_true) {
    EXPECT_EQ(a.T_map_scanner_true->matrix(), b.T_map_scanner_true->matrix());
  }
  EXPECT_EQ(a.T_map_scanner_estimated.matrix(), b.T_map_scanner_estimated.matrix());
  EXPECT_TRUE(SameBits(a.acquisition_duration_s, b.acquisition_duration_s));
  EXPECT_EQ(a.source, b.source);
}

Archive OpenOrDie(const std::string& path, const ArchiveOptions& options = {}) {
  auto archive = Archive::Open(path, options);
  EXPECT_TRUE(archive.ok()) << archive.error().ToString();
  return std::move(archive).value();
}

TEST(ArchiveTest, InMemoryRoundTripIsBitIdentical) {
  Archive archive = OpenOrDie(":memory:");
  EXPECT_EQ(archive.schema_version(), kArchiveSchemaVersion);
  EXPECT_EQ(archive.opened_at_version(), 0);
  for (bool optional : {true, false}) {
    const Scan scan = RandomScan(optional ? 1 : 2, 40, 55, optional);
    // A CRC that is not the points' is refused, and nothing is stored.
    const size_t scans_before = archive.ListScans().value().size();
    auto refused = archive.AddScan(scan, Origin("127.0.0.1:50051", 7), 0xDEADBEEF);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, ErrorCode::kDataLoss);
    EXPECT_NE(refused.error().message.find("the source reported deadbeef"), std::string::npos)
        << refused.error().message;
    EXPECT_EQ(archive.ListScans().value().size(), scans_before);
    auto id = archive.AddScan(scan, Origin("127.0.0.1:50051", 7), ScanPointsCrc32(scan));
    ASSERT_TRUE(id.ok()) << id.error().ToString();
    auto back = archive.LoadScan(*id);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_EQ(back->id, *id);
    ExpectIdentical(scan, *back);
    auto info = archive.GetScan(*id);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->origin.origin, "127.0.0.1:50051");
    EXPECT_EQ(info->origin.rover_scan_id, 7);
    EXPECT_EQ(info->stats.points_crc32, ScanPointsCrc32(scan));
    EXPECT_EQ(info->stats.points, static_cast<int64_t>(scan.size()));
  }
}

TEST(ArchiveTest, EmptyScanRoundTrips) {
  Archive archive = OpenOrDie(":memory:");
  Scan scan;
  scan.grid = {10, 10, -0.3, -0.3, 0.06, 0.06};
  scan.source = "sim";
  auto id = archive.AddScan(scan, Origin("offline", -1));  // no CRC given: computed
  ASSERT_TRUE(id.ok()) << id.error().ToString();
  auto back = archive.LoadScan(*id);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ExpectIdentical(scan, *back);
  auto info = archive.GetScan(*id);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->origin.rover_scan_id, -1);
}

TEST(ArchiveTest, FileSurvivesReopenWithWalAndForeignKeys) {
  const auto dir = test::TempDir("archive_file");
  const std::string path = (dir / "a.db").string();
  const Scan s1 = RandomScan(3, 30, 30, true);
  const Scan s2 = RandomScan(4, 20, 25, false);
  {
    Archive archive = OpenOrDie(path);
    ASSERT_TRUE(archive.AddScan(s1, Origin("a", 1)).ok());
    ASSERT_TRUE(archive.AddScan(s2, Origin("b", 2)).ok());
    auto mode = archive.database().QueryTexts("PRAGMA journal_mode");
    ASSERT_TRUE(mode.ok());
    EXPECT_EQ(mode->front(), "wal");
  }
  Archive archive = OpenOrDie(path);
  EXPECT_EQ(archive.opened_at_version(), kArchiveSchemaVersion);
  auto fk = archive.database().QueryInt("PRAGMA foreign_keys");
  ASSERT_TRUE(fk.ok());
  EXPECT_EQ(*fk, 1);
  auto list = archive.ListScans();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].origin.origin, "a");
  EXPECT_EQ((*list)[1].origin.rover_scan_id, 2);
  auto b1 = archive.LoadScan((*list)[0].archive_id);
  auto b2 = archive.LoadScan((*list)[1].archive_id);
  ASSERT_TRUE(b1.ok() && b2.ok());
  ExpectIdentical(s1, *b1);
  ExpectIdentical(s2, *b2);
  EXPECT_TRUE(archive.IntegrityCheck().ok());

  // Foreign keys are enforced: deleting a scan deletes its points with it.
  ASSERT_TRUE(archive.database().Exec("DELETE FROM scans WHERE id = 1").ok());
  auto points = archive.database().QueryInt("SELECT COUNT(*) FROM scan_points");
  ASSERT_TRUE(points.ok());
  EXPECT_EQ(*points, 1);
  EXPECT_FALSE(
      archive.database().Exec("INSERT INTO scan_points VALUES (99, x'', x'', NULL, NULL)").ok());
}

TEST(ArchiveTest, MigratesAVersion1Archive) {
  const auto dir = test::TempDir("archive_migrate");
  const std::string path = (dir / "v1.db").string();
  {
    ArchiveOptions v1;
    v1.target_schema_version = 1;
    Archive archive = OpenOrDie(path, v1);
    EXPECT_EQ(archive.schema_version(), 1);
    // A scan as a version-1 build wrote it: no origin, rover_scan_id or CRC columns.
    const double pose[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1};
    const double xyz[6] = {1.5, 2.5, 3.5, -1.0, -2.0, -3.0};
    const int32_t row_col[4] = {0, 1, 2, 3};
    auto insert = archive.database().Prepare(
        "INSERT INTO scans (id, stamp_unix_ns, source, points, grid_rows, grid_cols, "
        "azimuth_min_rad, elevation_min_rad, azimuth_step_rad, elevation_step_rad, "
        "acquisition_duration_s, t_map_scanner_true, t_map_scanner_estimated, archived_unix_ns) "
        "VALUES (1, 42, 'sim', 2, 4, 4, -0.1, -0.1, 0.05, 0.05, 0.001, NULL, ?, 0)");
    ASSERT_TRUE(insert.ok()) << insert.error().ToString();
    ASSERT_TRUE(
        insert->BindBlob(1, {reinterpret_cast<const unsigned char*>(pose), sizeof pose}).ok());
    ASSERT_TRUE(insert->Step().ok());
    auto points = archive.database().Prepare(
        "INSERT INTO scan_points (scan_id, xyz_m, row_col) VALUES (1, ?, ?)");
    ASSERT_TRUE(points.ok());
    ASSERT_TRUE(
        points->BindBlob(1, {reinterpret_cast<const unsigned char*>(xyz), sizeof xyz}).ok());
    ASSERT_TRUE(
        points->BindBlob(2, {reinterpret_cast<const unsigned char*>(row_col), sizeof row_col})
            .ok());
    ASSERT_TRUE(points->Step().ok());
  }
  {
    ArchiveOptions read_only;
    read_only.read_only = true;
    auto refused = Archive::Open(path, read_only);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
    EXPECT_NE(refused.error().message.find("needs migrating"), std::string::npos);
  }
  Archive archive = OpenOrDie(path);
  EXPECT_EQ(archive.opened_at_version(), 1);
  EXPECT_EQ(archive.schema_version(), kArchiveSchemaVersion);
  auto versions = archive.database().QueryInt("SELECT COUNT(*) FROM schema_version");
  ASSERT_TRUE(versions.ok());
  EXPECT_EQ(*versions, kArchiveSchemaVersion);
  auto scan = archive.LoadScan(1);
  ASSERT_TRUE(scan.ok()) << scan.error().ToString();
  ASSERT_EQ(scan->size(), 2u);
  EXPECT_EQ(scan->points_scanner[1], Eigen::Vector3d(-1.0, -2.0, -3.0));
  EXPECT_EQ(scan->row[1], 2);
  EXPECT_EQ(scan->col[1], 3);
  EXPECT_EQ(scan->T_map_scanner_estimated.translation(), Eigen::Vector3d(5, 6, 7));
  EXPECT_FALSE(scan->T_map_scanner_true.has_value());
  auto info = archive.GetScan(1);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->origin.origin, "");
  EXPECT_EQ(info->origin.rover_scan_id, -1);
  // New scans go in with the version-2 columns.
  auto id = archive.AddScan(RandomScan(5, 5, 5, false), Origin("new", 3));
  ASSERT_TRUE(id.ok()) << id.error().ToString();
  EXPECT_EQ(archive.GetScan(*id)->origin.origin, "new");
}

TEST(ArchiveTest, RefusesANewerSchema) {
  const auto dir = test::TempDir("archive_newer");
  const std::string path = (dir / "future.db").string();
  {
    Archive archive = OpenOrDie(path);
    ASSERT_TRUE(archive.database()
                    .Exec("INSERT INTO schema_version VALUES (99, 0, 'from the future')")
                    .ok());
  }
  auto refused = Archive::Open(path);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(refused.error().message.find("schema version 99 is newer"), std::string::npos)
      << refused.error().message;
}

TEST(ArchiveTest, RefusesAForeignSqliteFile) {
  const auto dir = test::TempDir("archive_foreign");
  const std::string path = (dir / "other.db").string();
  {
    auto db = Database::Open(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(db->Exec("CREATE TABLE users (name TEXT); INSERT INTO users VALUES ('x')").ok());
  }
  auto refused = Archive::Open(path);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(refused.error().message.find("not a Terramesh archive"), std::string::npos);
  EXPECT_NE(refused.error().message.find("users"), std::string::npos);
  EXPECT_NE(refused.error().message.find(path), std::string::npos);
  // The foreign file is left as it was.
  auto db = Database::Open(path, SQLITE_OPEN_READONLY);
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM sqlite_master"), 1);
}

TEST(ArchiveTest, RefusesAFileThatIsNotSqlite) {
  const auto dir = test::TempDir("archive_garbage");
  const std::string path = (dir / "garbage.db").string();
  {
    std::ofstream out(path, std::ios::binary);
    std::mt19937 rng(9);
    for (int i = 0; i < 8192; ++i) out.put(static_cast<char>(rng() & 0xff));
  }
  auto refused = Archive::Open(path);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kDataLoss);
  EXPECT_NE(refused.error().message.find("not a readable SQLite database"), std::string::npos)
      << refused.error().message;
}

TEST(ArchiveTest, RefusesADamagedArchive) {
  const auto dir = test::TempDir("archive_damaged");
  const std::string path = (dir / "damaged.db").string();
  {
    Archive archive = OpenOrDie(path);
    for (uint32_t i = 0; i < 4; ++i)
      ASSERT_TRUE(archive.AddScan(RandomScan(i, 30, 30, true), {}).ok());
  }
  ASSERT_FALSE(std::filesystem::exists(path + "-wal") &&
               std::filesystem::file_size(path + "-wal") > 0)
      << "the WAL should be checkpointed into the file on close";
  const auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 3 * 4096u);
  {
    // Page 2 onwards (the b-tree pages of the first tables) overwritten with noise.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    std::mt19937 rng(11);
    for (int i = 0; i < 2 * 4096; ++i) f.put(static_cast<char>(rng() & 0xff));
  }
  auto refused = Archive::Open(path);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kDataLoss) << refused.error().message;
  EXPECT_NE(refused.error().message.find(path), std::string::npos);
}

TEST(ArchiveTest, MissingFileWithoutCreateIsNotFound) {
  const auto dir = test::TempDir("archive_missing");
  ArchiveOptions options;
  options.create_if_missing = false;
  auto refused = Archive::Open((dir / "none.db").string(), options);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));
}

TEST(ArchiveTest, RefusesAnInvalidScanAndStoresNothing) {
  Archive archive = OpenOrDie(":memory:");
  Scan scan = RandomScan(6, 10, 10, false);
  scan.row.back() = 10;  // outside the 10-row grid
  auto id = archive.AddScan(scan, {});
  ASSERT_FALSE(id.ok());
  EXPECT_EQ(id.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(*archive.ScanCount(), 0);
  auto missing = archive.LoadScan(12345);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

TEST(ArchiveTest, CorruptPointBlobIsDataLoss) {
  Archive archive = OpenOrDie(":memory:");
  auto id = archive.AddScan(RandomScan(7, 10, 10, false), {});
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(archive.database().Exec("UPDATE scan_points SET xyz_m = x'0102'").ok());
  auto scan = archive.LoadScan(*id);
  ASSERT_FALSE(scan.ok());
  EXPECT_EQ(scan.error().code, ErrorCode::kDataLoss);
  EXPECT_NE(scan.error().message.find("xyz_m"), std::string::npos);
}

TEST(TransactionTest, RollsBackUnlessCommitted) {
  auto db = Database::Open(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  ASSERT_TRUE(db.ok());
  ASSERT_TRUE(db->Exec("CREATE TABLE t (v INTEGER)").ok());
  {
    auto tx = Transaction::Begin(*db);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (1)").ok());
    EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM t"), 1);
  }
  EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM t"), 0);
  {
    auto tx = Transaction::Begin(*db);
    ASSERT_TRUE(tx.ok());
    ASSERT_TRUE(db->Exec("INSERT INTO t VALUES (2)").ok());
    ASSERT_TRUE(tx->Commit().ok());
    EXPECT_TRUE(tx->committed());
  }
  EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM t"), 1);
}

TEST(TransactionTest, AFailedWriteInsideRollsBackTheWhole) {
  auto db = Database::Open(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  ASSERT_TRUE(db.ok());
  ASSERT_TRUE(db->Exec("CREATE TABLE t (v INTEGER UNIQUE)").ok());
  auto write_two = [&](int a, int b) -> Status {
    auto tx = Transaction::Begin(*db);
    if (!tx.ok()) return tx.error();
    TM_RETURN_IF_ERROR(db->Exec("INSERT INTO t VALUES (" + std::to_string(a) + ")"));
    TM_RETURN_IF_ERROR(db->Exec("INSERT INTO t VALUES (" + std::to_string(b) + ")"));
    return tx->Commit();
  };
  EXPECT_TRUE(write_two(1, 2).ok());
  const Status dup = write_two(3, 1);  // 1 violates UNIQUE: 3 must not stay either
  EXPECT_FALSE(dup.ok());
  EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM t"), 2);
  EXPECT_EQ(*db->QueryInt("SELECT COUNT(*) FROM t WHERE v = 3"), 0);
}

}  // namespace
}  // namespace terramesh::db
