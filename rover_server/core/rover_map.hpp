// The rover's map (docs/api.md, "The map"): the scan meshes with their map transforms (the
// registration issue's localization::ScanMap, indexed for visible sub-maps) composited over the
// a-priori terrain (common/terrain CompositeMap: the DEM made into a TIN, scan meshes replacing
// it where they cover it). Every change increments the version that plans and approvals are
// pinned to. The planner over the composite is rebuilt lazily, once per version. Thread-safe for
// readers (GetMap, GetMesh) while one activity at a time changes it (the state machine).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/core/triangle_mesh.hpp"
#include "common/localization/scan_map.hpp"
#include "common/localization/visible_submap.hpp"
#include "common/planning/planner.hpp"
#include "common/terrain/composite_map.hpp"
#include "common/terrain/dem_mesh.hpp"

namespace terramesh::rover {

struct MapScanRecord {
  int64_t scan_id = 0;
  Pose3 T_map_scanner = Pose3::Identity();
  int64_t faces = 0, vertices = 0;
  int64_t added_at_version = 0;
  bool in_composite = false;   // the composite took it (some of it lies over the a-priori map)
  std::string composite_note;  // why not, or the update's counts
};

struct MapSummary {
  int64_t version = 0;
  std::vector<MapScanRecord> scans;
  double prior_cell_m = 0.0;
  double prior_min_x_m = 0.0, prior_min_y_m = 0.0, prior_max_x_m = 0.0, prior_max_y_m = 0.0;
  int64_t prior_faces = 0;
  int64_t composite_faces = 0, composite_vertices = 0;
};

class RoverMap {
 public:
  static Result<std::unique_ptr<RoverMap>> Create(const terrain::DemRaster& prior,
                                                  const terrain::CompositeConfig& config = {});

  int64_t version() const;
  bool has_scans() const;

  // Adds a scan's mesh (scanner frame) at T_map_scanner: the scan map, its index and the
  // composite change; the version increments. A scan that lies entirely off the a-priori map
  // still joins the scan map (localisation uses it) and the record says why the composite did not
  // take it.
  Result<MapScanRecord> AddScan(int64_t scan_id, const TriangleMesh& mesh_scanner,
                                const Pose3& T_map_scanner);

  // For localisation (one activity at a time): the scan map and its index (null while empty).
  const localization::ScanMap& scan_map() const { return scans_; }
  const localization::MapIndex* index() const { return index_.get(); }

  // The composite indexed for visible sub-maps (built on first use after a change; one activity
  // at a time uses it).
  Result<const localization::MapIndex*> CompositeIndex();
  // The a-priori terrain alone, indexed (built once).
  Result<const localization::MapIndex*> PriorIndex();
  // The planner's mesh (map frame; face_source: scan id, -1 a-priori, -2 stitch) and its version.
  std::pair<TriangleMesh, int64_t> CompositeMesh() const;
  // The planner over the current composite (built on first use after a change).
  Result<planning::Planner*> Planner();
  MapSummary Summary() const;

 private:
  RoverMap() = default;
  mutable std::mutex mutex_;
  terrain::DemRaster prior_;
  std::unique_ptr<terrain::CompositeMap> composite_;
  localization::ScanMap scans_;
  std::unique_ptr<localization::MapIndex> index_;
  std::vector<MapScanRecord> records_;
  int64_t version_ = 1;
  int64_t prior_faces_ = 0;
  mutable std::optional<std::pair<TriangleMesh, int64_t>> mesh_cache_;
  std::unique_ptr<planning::Planner> planner_;
  std::unique_ptr<localization::MapIndex> composite_index_;
  int64_t composite_index_version_ = 0;
  std::unique_ptr<localization::MapIndex> prior_index_;
  int64_t planner_version_ = 0;
};

}  // namespace terramesh::rover
