#include "rover_server/core/rover_map.hpp"

namespace terramesh::rover {

Result<std::unique_ptr<RoverMap>> RoverMap::Create(const terrain::DemRaster& prior,
                                                   const terrain::CompositeConfig& config) {
  TM_RETURN_IF_ERROR(prior.Validate());
  auto composite = terrain::CompositeMap::Create(prior, config);
  if (!composite.ok()) {
    return Error{composite.error().code, "a-priori map: " + composite.error().message};
  }
  std::unique_ptr<RoverMap> map(new RoverMap());
  map->prior_ = prior;
  map->composite_ = std::make_unique<terrain::CompositeMap>(std::move(composite).value());
  map->prior_faces_ = static_cast<int64_t>(map->composite_->base().faces.size());
  return map;
}

int64_t RoverMap::version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

bool RoverMap::has_scans() const {
  std::lock_guard lock(mutex_);
  return !scans_.scans.empty();
}

Result<MapScanRecord> RoverMap::AddScan(int64_t scan_id, const TriangleMesh& mesh_scanner,
                                        const Pose3& T_map_scanner) {
  TM_RETURN_IF_ERROR(mesh_scanner.Validate());
  if (mesh_scanner.faces.empty()) {
    return InvalidArgument("scan " + std::to_string(scan_id) + ": its mesh has no faces");
  }
  localization::ScanMap next = scans_;
  for (const auto& s : next.scans) {
    if (s.scan_id == scan_id) {
      return InvalidArgument("scan " + std::to_string(scan_id) + " is already in the map");
    }
  }
  localization::MapScan added;
  added.scan_id = scan_id;
  added.mesh_scanner = mesh_scanner;
  added.T_map_scanner = T_map_scanner;
  next.scans.push_back(added);
  auto index = localization::MapIndex::Build(next);
  if (!index.ok()) return Error{index.error().code, "map index: " + index.error().message};

  TriangleMesh in_map = mesh_scanner;
  for (auto& v : in_map.vertices) v = T_map_scanner * v;
  MapScanRecord record;
  record.scan_id = scan_id;
  record.T_map_scanner = T_map_scanner;
  record.faces = static_cast<int64_t>(mesh_scanner.faces.size());
  record.vertices = static_cast<int64_t>(mesh_scanner.vertices.size());
  std::lock_guard lock(mutex_);
  auto update = composite_->AddScan(static_cast<int32_t>(scan_id), in_map);
  if (update.ok()) {
    record.in_composite = true;
    record.composite_note = std::to_string(update->scan_faces_in - update->scan_faces_dropped) +
                            " scan faces replace " + std::to_string(update->base_faces_replaced) +
                            " a-priori faces (" + std::to_string(update->stitch_faces) +
                            " stitch faces)";
  } else {
    record.composite_note = "not in the composite: " + update.error().message;
  }
  scans_ = std::move(next);
  index_ = std::make_unique<localization::MapIndex>(std::move(index).value());
  ++version_;
  record.added_at_version = version_;
  records_.push_back(record);
  mesh_cache_.reset();
  return record;
}

std::pair<TriangleMesh, int64_t> RoverMap::CompositeMesh() const {
  std::lock_guard lock(mutex_);
  if (!mesh_cache_ || mesh_cache_->second != version_) {
    mesh_cache_ = std::make_pair(composite_->Mesh(), version_);
  }
  return *mesh_cache_;
}

Result<const localization::MapIndex*> RoverMap::CompositeIndex() {
  auto [mesh, version] = CompositeMesh();
  std::lock_guard lock(mutex_);
  if (!composite_index_ || composite_index_version_ != version) {
    auto index = localization::MapIndex::Build(std::move(mesh));
    if (!index.ok()) return Error{index.error().code, "map index: " + index.error().message};
    composite_index_ = std::make_unique<localization::MapIndex>(std::move(index).value());
    composite_index_version_ = version;
  }
  return static_cast<const localization::MapIndex*>(composite_index_.get());
}

Result<const localization::MapIndex*> RoverMap::PriorIndex() {
  std::lock_guard lock(mutex_);
  if (!prior_index_) {
    auto index = localization::MapIndex::Build(composite_->base());
    if (!index.ok()) return Error{index.error().code, "prior index: " + index.error().message};
    prior_index_ = std::make_unique<localization::MapIndex>(std::move(index).value());
  }
  return static_cast<const localization::MapIndex*>(prior_index_.get());
}

Result<planning::Planner*> RoverMap::Planner() {
  auto [mesh, version] = CompositeMesh();
  std::lock_guard lock(mutex_);
  if (!planner_ || planner_version_ != version) {
    auto planner = planning::Planner::Create(std::move(mesh));
    if (!planner.ok()) return Error{planner.error().code, "planner: " + planner.error().message};
    planner_ = std::make_unique<planning::Planner>(std::move(planner).value());
    planner_version_ = version;
  }
  return planner_.get();
}

MapSummary RoverMap::Summary() const {
  MapSummary s;
  const auto [mesh, version] = CompositeMesh();
  std::lock_guard lock(mutex_);
  s.version = version_;
  s.scans = records_;
  s.prior_cell_m = prior_.cell_x_m;
  s.prior_min_x_m = prior_.origin_x_m + 0.5 * prior_.cell_x_m;
  s.prior_max_x_m = prior_.origin_x_m + (prior_.cols - 0.5) * prior_.cell_x_m;
  s.prior_max_y_m = prior_.origin_y_m - 0.5 * prior_.cell_y_m;
  s.prior_min_y_m = prior_.origin_y_m - (prior_.rows - 0.5) * prior_.cell_y_m;
  s.prior_faces = prior_faces_;
  s.composite_faces = static_cast<int64_t>(mesh.faces.size());
  s.composite_vertices = static_cast<int64_t>(mesh.vertices.size());
  return s;
}

}  // namespace terramesh::rover
