#include "rover_server/mapping_service.hpp"

#include <chrono>
#include <cmath>
#include <string>

#include "proto/convert/convert.hpp"
#include "proto/convert/mesh_chunks.hpp"
#include "proto/convert/scan_chunks.hpp"
#include "proto/convert/status_convert.hpp"
#include "rover_server/service_util.hpp"

namespace terramesh::rover {
namespace {

// One progress message per percent of the scan reached: at most 101 per scan, however many rows.
int PercentBucket(double fraction) { return static_cast<int>(std::floor(fraction * 100.0 + 1e-9)); }

constexpr const char* kAcquireScan = "terramesh.v1.Mapping.AcquireScan";
constexpr const char* kGetScan = "terramesh.v1.Mapping.GetScan";
constexpr const char* kBuildMesh = "terramesh.v1.Mapping.BuildMesh";
constexpr const char* kGetMesh = "terramesh.v1.Mapping.GetMesh";
constexpr const char* kListScans = "terramesh.v1.Mapping.ListScans";
constexpr const char* kGetMap = "terramesh.v1.Mapping.GetMap";

}  // namespace

grpc::Status MappingService::AcquireScan(grpc::ServerContext* context,
                                         const v1::AcquireScanRequest* request,
                                         grpc::ServerWriter<v1::AcquireScanResponse>* writer) {
  auto call = gate_.Admit(*context, kAcquireScan, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  const grpc::Status status = RunAcquireScan(*call, context, request, writer);
  gate_.Record(*call, status);
  return status;
}

grpc::Status MappingService::RunAcquireScan(const Call& call, grpc::ServerContext* context,
                                            const v1::AcquireScanRequest* request,
                                            grpc::ServerWriter<v1::AcquireScanResponse>* writer) {
  auto ticket = rover_.requests().Begin(KeyOf(call, LeaseScope(request->lease().epoch())));
  if (!ticket.ok()) return proto::ToGrpcStatus(ticket.error());
  if (const auto& replay = ticket->replay()) {
    // A retry: the scan was taken once; send its result again.
    v1::AcquireScanResponse done;
    done.ParseFromString(replay->response);
    writer->Write(done);
    return grpc::Status::OK;
  }
  const auto start = std::chrono::steady_clock::now();
  enum class Stop { kNo, kCancelled, kDeadline, kWriteFailed };
  Stop stop = Stop::kNo;
  int last_bucket = -1;
  auto progress = [&](double fraction) {
    if (std::chrono::system_clock::now() > context->deadline()) {
      stop = Stop::kDeadline;
      return false;
    }
    if (context->IsCancelled()) {
      stop = Stop::kCancelled;
      return false;
    }
    if (const int bucket = PercentBucket(fraction); bucket > last_bucket) {
      last_bucket = bucket;
      v1::AcquireScanResponse msg;
      auto* p = msg.mutable_progress();
      p->set_fraction(fraction);
      p->set_stage("scanning");
      p->set_elapsed_s(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (!writer->Write(msg)) {
        stop = Stop::kWriteFailed;
        return false;
      }
    }
    return true;
  };
  auto kept = rover_.AcquireScan(FromProto(request->lease()), request->noise_seed(), progress);
  switch (stop) {
    case Stop::kDeadline:
      return {grpc::StatusCode::DEADLINE_EXCEEDED, "AcquireScan: deadline passed mid-scan"};
    case Stop::kCancelled:
    case Stop::kWriteFailed:
      return {grpc::StatusCode::CANCELLED, "AcquireScan: cancelled by the client"};
    case Stop::kNo:
      break;
  }
  if (!kept.ok()) return proto::ToGrpcStatus(kept.error());
  v1::AcquireScanResponse done;
  auto* d = done.mutable_done();
  proto::ToProto(kept->stats, d->mutable_stats());
  d->set_noise_seed(kept->noise_seed);
  proto::ToProto(kept->T_map_base, d->mutable_t_map_base_true());
  d->set_compute_s(kept->compute_s);
  ticket->Finish(RecordedOutcome::Success(done.SerializeAsString()));
  if (!writer->Write(done)) {
    return {grpc::StatusCode::CANCELLED, "AcquireScan: the client went away; scan " +
                                             std::to_string(kept->stats.scan_id) + " is kept"};
  }
  return grpc::Status::OK;
}

grpc::Status MappingService::GetScan(grpc::ServerContext* context,
                                     const v1::GetScanRequest* request,
                                     grpc::ServerWriter<v1::ScanChunk>* writer) {
  auto call = gate_.Admit(*context, kGetScan, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  auto per_chunk = proto::ResolvePointsPerChunk(request->max_points_per_chunk());
  if (!per_chunk.ok()) return proto::ToGrpcStatus(per_chunk.error());
  auto kept = rover_.GetScan(request->scan_id());
  if (!kept.ok()) return proto::ToGrpcStatus(kept.error());
  const Scan& scan = *kept->scan;
  const int32_t count = proto::ChunkCount(static_cast<int64_t>(scan.size()), *per_chunk);
  v1::ScanChunk chunk;
  for (int32_t k = 0; k < count; ++k) {
    if (context->IsCancelled()) {
      return {grpc::StatusCode::CANCELLED, "GetScan: cancelled by the client"};
    }
    proto::FillScanChunk(scan, kept->stats, k, *per_chunk, &chunk);
    if (!writer->Write(chunk)) {
      return {grpc::StatusCode::CANCELLED, "GetScan: the client went away at chunk " +
                                               std::to_string(k) + " of " + std::to_string(count)};
    }
  }
  return grpc::Status::OK;
}

grpc::Status MappingService::ListScans(grpc::ServerContext* context,
                                       const v1::ListScansRequest* request,
                                       v1::ListScansResponse* response) {
  auto call = gate_.Admit(*context, kListScans, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  for (const KeptScan& kept : rover_.ListScans()) {
    proto::ToProto(kept.stats, response->add_scans());
  }
  return grpc::Status::OK;
}

grpc::Status MappingService::BuildMesh(grpc::ServerContext* context,
                                       const v1::BuildMeshRequest* request,
                                       grpc::ServerWriter<v1::BuildMeshResponse>* writer) {
  auto call = gate_.Admit(*context, kBuildMesh, *request, request->request_id());
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  const grpc::Status status = RunBuildMesh(*call, context, request, writer);
  gate_.Record(*call, status);
  return status;
}

grpc::Status MappingService::RunBuildMesh(const Call& call, grpc::ServerContext* context,
                                          const v1::BuildMeshRequest* request,
                                          grpc::ServerWriter<v1::BuildMeshResponse>* writer) {
  auto ticket = rover_.requests().Begin(KeyOf(call, LeaseScope(request->lease().epoch())));
  if (!ticket.ok()) return proto::ToGrpcStatus(ticket.error());
  if (const auto& replay = ticket->replay()) {
    v1::BuildMeshResponse done;
    done.ParseFromString(replay->response);
    writer->Write(done);
    return grpc::Status::OK;
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  {
    v1::BuildMeshResponse msg;
    msg.mutable_progress()->set_stage("meshing");
    msg.mutable_progress()->set_fraction(0.0);
    if (!writer->Write(msg)) return ContextStatus(context, "BuildMesh");
  }
  BuildMeshOptions options;
  options.cv_threshold_pct = request->cv_threshold_pct();
  options.max_perimeter_m = request->max_perimeter_m();
  options.skip_decimation = request->skip_decimation();
  // Each stage's progress is written as it ends; a cancelled call stops between stages.
  auto mesh = rover_.BuildMesh(
      FromProto(request->lease()), request->scan_id(), options, [&] { return CallAlive(context); },
      [&](std::string_view stage, double fraction, double) {
        v1::BuildMeshResponse msg;
        msg.mutable_progress()->set_stage(std::string(stage));
        msg.mutable_progress()->set_fraction(fraction);
        msg.mutable_progress()->set_elapsed_s(elapsed());
        return writer->Write(msg);
      });
  if (!mesh.ok()) {
    if (!CallAlive(context)) return ContextStatus(context, "BuildMesh");
    return proto::ToGrpcStatus(mesh.error());
  }
  v1::BuildMeshResponse done;
  v1::MeshBuilt* d = done.mutable_done();
  v1::MeshStats* st = d->mutable_stats();
  st->set_mesh_id(mesh->scan_id);
  st->set_vertices(static_cast<int64_t>(mesh->mesh->vertices.size()));
  st->set_faces(static_cast<int64_t>(mesh->mesh->faces.size()));
  st->set_frame("scanner");
  auto scan = rover_.GetScan(request->scan_id());
  if (scan.ok()) proto::ToProto(scan->scan->T_map_scanner_estimated, st->mutable_t_map_mesh());
  st->set_crc32(proto::MeshCrc32(*mesh->mesh));
  d->set_points(mesh->points);
  d->set_delaunay_triangles(mesh->delaunay_triangles);
  d->set_removed_cv(mesh->removed_cv);
  d->set_removed_perimeter(mesh->removed_perimeter);
  d->set_filtered_triangles(mesh->filtered_triangles);
  d->set_decimated_triangles(mesh->decimated_triangles);
  d->set_cv_threshold_pct(mesh->cv_threshold_pct);
  d->set_max_perimeter_m(mesh->max_perimeter_m);
  d->set_delaunay_s(mesh->times.delaunay_s);
  d->set_shadow_filter_s(mesh->times.shadow_filter_s);
  d->set_decimation_s(mesh->times.decimation_s);
  d->set_total_s(mesh->times.total_s);
  ticket->Finish(RecordedOutcome::Success(done.SerializeAsString()));
  if (!writer->Write(done)) return ContextStatus(context, "BuildMesh");
  return grpc::Status::OK;
}

grpc::Status MappingService::GetMesh(grpc::ServerContext* context,
                                     const v1::GetMeshRequest* request,
                                     grpc::ServerWriter<v1::MeshChunk>* writer) {
  auto call = gate_.Admit(*context, kGetMesh, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  auto per_chunk = proto::ResolveElementsPerChunk(request->max_elements_per_chunk());
  if (!per_chunk.ok()) return proto::ToGrpcStatus(per_chunk.error());
  std::shared_ptr<const TriangleMesh> mesh;
  proto::MeshStreamInfo info;
  if (request->mesh_case() == v1::GetMeshRequest::kCompositeMap && request->composite_map()) {
    auto composite = rover_.CompositeMesh();
    if (!composite.ok()) return proto::ToGrpcStatus(composite.error());
    mesh = std::make_shared<const TriangleMesh>(std::move(composite->first));
    info.frame = "map";
    info.map_version = composite->second;
  } else if (request->mesh_case() == v1::GetMeshRequest::kScanId) {
    auto kept = rover_.GetMesh(request->scan_id());
    if (!kept.ok()) return proto::ToGrpcStatus(kept.error());
    mesh = kept->mesh;
    info.mesh_id = kept->scan_id;
    info.frame = "scanner";
    auto scan = rover_.GetScan(kept->scan_id);
    if (scan.ok()) info.T_map_mesh = scan->scan->T_map_scanner_estimated;
  } else {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "mesh: set scan_id or composite_map (neither was given)"};
  }
  const uint32_t crc = proto::MeshCrc32(*mesh);
  const int32_t count = proto::MeshChunkCount(*mesh, *per_chunk);
  v1::MeshChunk chunk;
  for (int32_t k = 0; k < count; ++k) {
    if (context->IsCancelled()) return ContextStatus(context, "GetMesh");
    proto::FillMeshChunk(*mesh, info, crc, k, *per_chunk, &chunk);
    if (!writer->Write(chunk)) {
      return {grpc::StatusCode::CANCELLED, "GetMesh: the client went away at chunk " +
                                               std::to_string(k) + " of " + std::to_string(count)};
    }
  }
  return grpc::Status::OK;
}

grpc::Status MappingService::GetMap(grpc::ServerContext* context, const v1::GetMapRequest* request,
                                    v1::MapInfo* response) {
  auto call = gate_.Admit(*context, kGetMap, *request, "");
  if (!call.ok()) return proto::ToGrpcStatus(call.error());
  auto map = rover_.Map();
  if (!map.ok()) return proto::ToGrpcStatus(map.error());
  response->set_map_version(map->version);
  for (const MapScanRecord& s : map->scans) {
    v1::MapScanInfo* m = response->add_scans();
    m->set_scan_id(s.scan_id);
    proto::ToProto(s.T_map_scanner, m->mutable_t_map_scanner());
    m->set_faces(s.faces);
    m->set_vertices(s.vertices);
    m->set_added_at_version(s.added_at_version);
  }
  response->set_prior_cell_m(map->prior_cell_m);
  response->set_prior_min_x_m(map->prior_min_x_m);
  response->set_prior_min_y_m(map->prior_min_y_m);
  response->set_prior_max_x_m(map->prior_max_x_m);
  response->set_prior_max_y_m(map->prior_max_y_m);
  response->set_prior_faces(map->prior_faces);
  response->set_composite_faces(map->composite_faces);
  response->set_composite_vertices(map->composite_vertices);
  response->set_composite_method(
      "common/terrain CompositeMap: a-priori DEM as a full-grid TIN, each scan mesh replacing "
      "the a-priori faces it covers, stitched by a constrained Delaunay fill");
  return grpc::Status::OK;
}

}  // namespace terramesh::rover
