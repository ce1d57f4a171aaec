#include "rover_server/drivers/archive_scans.hpp"

#include "db/archive.hpp"

namespace terramesh::rover {

ArchiveScans::~ArchiveScans() = default;

Result<std::unique_ptr<ArchiveScans>> ArchiveScans::Open(const std::string& path,
                                                         int64_t mission_id) {
  const std::string at = "--replay " + path + ": ";
  if (mission_id < 0) {
    return InvalidArgument("--replay-mission: " + std::to_string(mission_id) +
                           " (a mission id is positive; 0: the archive's only mission)");
  }
  db::ArchiveOptions options;
  options.create_if_missing = false;
  options.read_only = true;
  auto archive = db::Archive::Open(path, options);
  if (!archive.ok()) return Error{archive.error().code, "--replay: " + archive.error().message};
  auto missions = archive->ListMissions();
  if (!missions.ok()) return Error{missions.error().code, at + missions.error().message};
  std::string listing;
  for (const db::MissionRecord& m : *missions) {
    listing += (listing.empty() ? "" : ", ") + std::to_string(m.id) + " '" + m.name + "'";
  }
  if (missions->empty()) return FailedPrecondition(at + "the archive holds no mission");
  if (mission_id == 0) {
    if (missions->size() > 1) {
      return InvalidArgument(at + "the archive holds " + std::to_string(missions->size()) +
                             " missions (" + listing + "): name one with --replay-mission");
    }
    mission_id = missions->front().id;
  }
  const db::MissionRecord* mission = nullptr;
  for (const db::MissionRecord& m : *missions) {
    if (m.id == mission_id) mission = &m;
  }
  if (mission == nullptr) {
    return NotFound(at + "no mission " + std::to_string(mission_id) + " (the archive holds " +
                    listing + ")");
  }
  auto scans = archive->ListScans(mission_id);
  if (!scans.ok()) return Error{scans.error().code, at + scans.error().message};
  if (scans->empty()) {
    return FailedPrecondition(
        at + "mission " + std::to_string(mission_id) + " '" + mission->name + "' has no scans" +
        (mission->kind == db::MissionKind::kImported
             ? " (an imported robot log: its point clouds are not static scans with poses)"
             : ""));
  }
  std::unique_ptr<ArchiveScans> out(new ArchiveScans());
  out->archive_ = std::make_unique<db::Archive>(std::move(archive).value());
  out->path_ = path;
  out->mission_id_ = mission_id;
  for (const db::ArchivedScan& s : *scans) out->scan_ids_.push_back(s.archive_id);
  auto first = out->Load(0, Pose3::Identity());
  if (!first.ok()) return first.error();
  out->first_pose_is_truth_ = first->T_map_scanner_true.has_value();
  out->T_map_scanner_first_ = first->T_map_scanner_true.value_or(first->T_map_scanner_estimated);
  return out;
}

std::string ArchiveScans::Describe() const {
  return "archive " + path_ + " mission " + std::to_string(mission_id_);
}

Result<Scan> ArchiveScans::Load(size_t index, const Pose3& /*T_map_scanner_passing*/) {
  TM_CHECK(index < scan_ids_.size()) << index << " " << scan_ids_.size();
  const int64_t id = scan_ids_[index];
  auto scan = archive_->LoadScan(id);
  if (!scan.ok()) {
    return Error{scan.error().code, "replay " + Describe() + ": scan " + std::to_string(id) + ": " +
                                        scan.error().message};
  }
  scan->source = "archive " + path_ + " scan " + std::to_string(id);
  return scan;
}

}  // namespace terramesh::rover
