// Archive::ContentDigest: a SHA-256 of what a mission's run produced, in a canonical order, without
// what may differ between two runs of the same inputs: wall-clock stamps, compute times, request
// ids (they carry the mission's random uid), the server's address and the audit trail (its peers).
// Two runs on the lockstep clock give the same digest; a part that differs says where.
#include <openssl/evp.h>

#include <cstring>
#include <memory>

#include "db/archive.hpp"
#include "db/blob_codec.hpp"

namespace terramesh::db {
namespace {

using internal::Prefixed;

struct MdFree {
  void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};

std::string Hex(const unsigned char* md, unsigned int n) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < n; ++i) {
    out.push_back(kHex[md[i] >> 4]);
    out.push_back(kHex[md[i] & 15]);
  }
  return out;
}

// One part: the rows of `sql` (bound to the mission id as ?1), each column fed with its type.
Result<ArchiveDigestPart> DigestPart(Database& db, const std::string& name, const char* sql,
                                     int64_t mission_id) {
  auto s = db.Prepare(sql);
  if (!s.ok()) return s.error();
  TM_RETURN_IF_ERROR(s->BindInt64(1, mission_id));
  std::unique_ptr<EVP_MD_CTX, MdFree> ctx(EVP_MD_CTX_new());
  EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr);
  ArchiveDigestPart part;
  part.name = name;
  const auto feed = [&](const void* data, size_t n) { EVP_DigestUpdate(ctx.get(), data, n); };
  while (true) {
    auto row = s->Step();
    if (!row.ok()) return row.error();
    if (!*row) break;
    ++part.rows;
    for (int c = 0; c < s->ColumnCount(); ++c) {
      const int type = s->ColumnType(c);
      const unsigned char tag = static_cast<unsigned char>(type);
      feed(&tag, 1);
      switch (type) {
        case kColumnInteger: {
          const int64_t v = s->ColumnInt64(c);
          feed(&v, sizeof v);
          break;
        }
        case kColumnFloat: {
          const double v = s->ColumnDouble(c);
          feed(&v, sizeof v);
          break;
        }
        case kColumnText: {
          const std::string v = s->ColumnText(c);
          const uint64_t n = v.size();
          feed(&n, sizeof n);
          feed(v.data(), v.size());
          break;
        }
        case kColumnBlob: {
          const auto v = s->ColumnBlob(c);
          const uint64_t n = v.size();
          feed(&n, sizeof n);
          feed(v.data(), v.size());
          break;
        }
        default:  // NULL: the tag alone
          break;
      }
    }
  }
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_DigestFinal_ex(ctx.get(), md, &n);
  part.sha256 = Hex(md, n);
  return part;
}

}  // namespace

Result<ArchiveDigest> Archive::ContentDigest(int64_t mission_id) {
  auto mission = GetMission(mission_id);
  if (!mission.ok()) return mission.error();
  // (part, rows in a canonical order): ids are the archive's own and follow the run's order.
  static const std::pair<const char*, const char*> kParts[] = {
      {"goals",
       "SELECT goal_index, x_m, y_m, tolerance_m, reached_unix_ns IS NOT NULL FROM mission_goals "
       "WHERE mission_id = ?1 ORDER BY goal_index"},
      {"scans",
       "SELECT s.rover_scan_id, s.stamp_unix_ns, s.points, s.grid_rows, s.grid_cols, "
       "s.azimuth_min_rad, s.elevation_min_rad, s.azimuth_step_rad, s.elevation_step_rad, "
       "s.acquisition_duration_s, s.t_map_scanner_true, s.t_map_scanner_estimated, "
       "s.points_crc32, p.xyz_m, p.row_col, p.intensity, p.time_offset_s FROM scans s "
       "JOIN scan_points p ON p.scan_id = s.id WHERE s.mission_id = ?1 ORDER BY s.id"},
      {"meshes",
       "SELECT rover_mesh_id, frame, t_map_mesh, vertices, faces, vertex_xyz_m, face_vertices, "
       "face_source FROM meshes WHERE mission_id = ?1 ORDER BY id"},
      {"maps",
       "SELECT m.rover_map_version, s.rover_scan_id, x.t_map_scanner FROM maps m "
       "JOIN map_scans x ON x.map_id = m.id JOIN scans s ON s.id = x.scan_id "
       "WHERE m.mission_id = ?1 ORDER BY m.id, s.rover_scan_id"},
      {"plans",
       "SELECT p.rover_plan_id, p.cost_function, p.start_x_m, p.start_y_m, p.start_z_m, "
       "p.goal_x_m, p.goal_y_m, p.goal_z_m, p.length_m, p.cost, p.map_version, s.segment_index, "
       "s.waypoints, s.waypoints_m, s.length_m, s.max_slope_rad, s.cost, s.segment_hash "
       "FROM plans p JOIN plan_segments s ON s.plan_id = p.id WHERE p.mission_id = ?1 "
       "ORDER BY p.id, s.segment_index"},
      {"approvals",
       "SELECT p.rover_plan_id, a.segment_index, a.decision, a.operator, a.policy, "
       "a.segment_hash, a.reason FROM approvals a JOIN plans p ON p.id = a.plan_id "
       "WHERE p.mission_id = ?1 ORDER BY a.id"},
      {"executions",
       "SELECT p.rover_plan_id, e.segment_index, e.outcome, e.distance_m, "
       "e.t_map_base_estimated_end, e.t_map_base_true_end, e.message FROM executions e "
       "JOIN plans p ON p.id = e.plan_id WHERE p.mission_id = ?1 ORDER BY e.id"},
      {"telemetry",
       "SELECT rover_session, stamp_unix_ns, state, x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad, "
       "true_x_m, true_y_m, true_z_m, true_roll_rad, true_pitch_rad, true_yaw_rad, speed_mps, "
       "yaw_rate_radps, cross_track_error_m, heading_error_rad, position_sigma_m FROM telemetry "
       "WHERE mission_id = ?1 ORDER BY rover_session, stamp_unix_ns"},
      {"rover_events",
       "SELECT stamp_unix_ns, kind, message FROM events WHERE mission_id = ?1 "
       "AND kind LIKE 'rover.%' ORDER BY stamp_unix_ns, request_id"},
  };
  ArchiveDigest out;
  std::unique_ptr<EVP_MD_CTX, MdFree> all(EVP_MD_CTX_new());
  EVP_DigestInit_ex(all.get(), EVP_sha256(), nullptr);
  for (const auto& [name, sql] : kParts) {
    auto part = DigestPart(db_, name, sql, mission_id);
    if (!part.ok()) return Prefixed(path(), part.error());
    EVP_DigestUpdate(all.get(), part->name.data(), part->name.size());
    EVP_DigestUpdate(all.get(), part->sha256.data(), part->sha256.size());
    out.parts.push_back(std::move(part).value());
  }
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_DigestFinal_ex(all.get(), md, &n);
  out.sha256 = Hex(md, n);
  return out;
}

}  // namespace terramesh::db
