// The scans of an archived mission as a replay source (docs/api.md, "--replay"): the ground
// archive (db/archive.hpp) opened read-only, the mission's scans in archive order, each with its
// archived poses (T_map_scanner_estimated, and the simulator's truth when the archive has it) and
// its points bit for bit; `source` names the archive and the scan's archive id.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "rover_server/drivers/lidar_driver.hpp"

namespace terramesh::db {
class Archive;
}  // namespace terramesh::db

namespace terramesh::rover {

class ArchiveScans final : public ScanSource {
 public:
  // Opens `path` read-only (it is never written) and lists mission `mission_id`'s scans; 0: the
  // archive's only mission. Errors name the archive and what is wrong: a missing or damaged file
  // or one that is no archive (NotFound / InvalidArgument / DataLoss, from db::Archive::Open), no
  // mission `mission_id` (NotFound, naming the missions there are), several missions and none
  // named, a mission without scans (FailedPrecondition; an imported robot log's point clouds are
  // not static scans), a first scan that does not load.
  static Result<std::unique_ptr<ArchiveScans>> Open(const std::string& path, int64_t mission_id);
  ~ArchiveScans() override;

  int64_t mission_id() const { return mission_id_; }
  // Where the mission's first scan was taken: the simulator's truth when the archive holds it (the
  // points were taken there), else the archived estimate. The rover starts there.
  const Pose3& T_map_scanner_first() const { return T_map_scanner_first_; }
  bool first_pose_is_truth() const { return first_pose_is_truth_; }

  size_t size() const override { return scan_ids_.size(); }
  std::string Describe() const override;
  Result<Scan> Load(size_t index, const Pose3& T_map_scanner_passing) override;

 private:
  ArchiveScans() = default;
  std::unique_ptr<db::Archive> archive_;
  std::string path_;
  int64_t mission_id_ = 0;
  std::vector<int64_t> scan_ids_;  // archive ids, in archive order
  Pose3 T_map_scanner_first_ = Pose3::Identity();
  bool first_pose_is_truth_ = false;
};

}  // namespace terramesh::rover
