#include "proto/convert/scan_chunks.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <vector>

#include "proto/convert/convert.hpp"

namespace terramesh::proto {
Result<int32_t> ResolvePointsPerChunk(int32_t requested) {
  if (requested == 0) return kDefaultPointsPerChunk;
  if (requested < 0 || requested > kMaxPointsPerChunk) {
    return InvalidArgument("max_points_per_chunk: " + std::to_string(requested) +
                           " (expected 0 for the default, or 1.." +
                           std::to_string(kMaxPointsPerChunk) + ")");
  }
  return requested;
}

int32_t ChunkCount(int64_t points, int32_t points_per_chunk) {
  TM_CHECK(points_per_chunk > 0) << points_per_chunk;
  TM_CHECK(points >= 0) << points;
  return static_cast<int32_t>(
      std::max<int64_t>(1, (points + points_per_chunk - 1) / points_per_chunk));
}

void FillScanChunk(const Scan& scan, const ScanStats& stats, int32_t index,
                   int32_t points_per_chunk, v1::ScanChunk* out) {
  const int64_t n = static_cast<int64_t>(scan.size());
  const int32_t count = ChunkCount(n, points_per_chunk);
  TM_CHECK(index >= 0 && index < count) << "index=" << index << " count=" << count;
  out->Clear();
  if (index == 0) ToProto(stats, out->mutable_stats());
  out->set_chunk_index(index);
  out->set_chunk_count(count);
  const int64_t begin = int64_t{index} * points_per_chunk;
  const int64_t end = std::min(n, begin + points_per_chunk);
  out->set_first_point(begin);
  const int size = static_cast<int>(end - begin);
  out->mutable_x_m()->Reserve(size);
  out->mutable_y_m()->Reserve(size);
  out->mutable_z_m()->Reserve(size);
  out->mutable_row()->Reserve(size);
  out->mutable_col()->Reserve(size);
  for (int64_t i = begin; i < end; ++i) {
    const auto k = static_cast<size_t>(i);
    out->add_x_m(scan.points_scanner[k].x());
    out->add_y_m(scan.points_scanner[k].y());
    out->add_z_m(scan.points_scanner[k].z());
    out->add_row(scan.row[k]);
    out->add_col(scan.col[k]);
    if (scan.has_intensity()) out->add_intensity(scan.intensity[k]);
    if (scan.has_time()) out->add_time_offset_s(scan.time_offset_s[k]);
  }
}

Status ScanAssembler::Add(const v1::ScanChunk& chunk) {
  const std::string where = "chunk " + std::to_string(chunk.chunk_index()) + ": ";
  if (chunk.chunk_index() != next_index_) {
    return DataLoss(where + "out of order (expected chunk " + std::to_string(next_index_) + ")");
  }
  if (next_index_ == 0) {
    if (!chunk.has_stats()) return DataLoss(where + "the first chunk has no stats");
    auto stats = FromProto(chunk.stats());
    if (!stats.ok()) return Error{ErrorCode::kDataLoss, where + stats.error().message};
    stats_ = *stats;
    have_stats_ = true;
    chunk_count_ = chunk.chunk_count();
    if (chunk_count_ < 1) {
      return DataLoss(where + "chunk_count " + std::to_string(chunk_count_));
    }
    scan_.id = stats_.scan_id;
    scan_.stamp = stats_.stamp;
    scan_.grid = stats_.grid;
    scan_.T_map_scanner_true = stats_.T_map_scanner_true;
    scan_.T_map_scanner_estimated = stats_.T_map_scanner_estimated;
    scan_.acquisition_duration_s = stats_.acquisition_duration_s;
    scan_.source = stats_.source;
    const auto n = static_cast<size_t>(stats_.points);
    scan_.points_scanner.reserve(n);
    scan_.row.reserve(n);
    scan_.col.reserve(n);
    if (stats_.has_intensity) scan_.intensity.reserve(n);
    if (stats_.has_time) scan_.time_offset_s.reserve(n);
  } else if (chunk.chunk_count() != chunk_count_) {
    return DataLoss(where + "chunk_count " + std::to_string(chunk.chunk_count()) +
                    " != " + std::to_string(chunk_count_));
  }
  if (next_index_ >= chunk_count_) {
    return DataLoss(where + "beyond the announced " + std::to_string(chunk_count_) + " chunks");
  }
  if (chunk.first_point() != static_cast<int64_t>(scan_.size())) {
    return DataLoss(where + "first_point " + std::to_string(chunk.first_point()) + ", expected " +
                    std::to_string(scan_.size()));
  }
  const int n = chunk.x_m_size();
  if (chunk.y_m_size() != n || chunk.z_m_size() != n || chunk.row_size() != n ||
      chunk.col_size() != n) {
    return DataLoss(where + "x_m, y_m, z_m, row, col differ in length");
  }
  if (chunk.intensity_size() != (stats_.has_intensity ? n : 0)) {
    return DataLoss(where + "intensity has " + std::to_string(chunk.intensity_size()) +
                    " values for " + std::to_string(n) + " points");
  }
  if (chunk.time_offset_s_size() != (stats_.has_time ? n : 0)) {
    return DataLoss(where + "time_offset_s has " + std::to_string(chunk.time_offset_s_size()) +
                    " values for " + std::to_string(n) + " points");
  }
  if (static_cast<int64_t>(scan_.size()) + n > stats_.points) {
    return DataLoss(where + "more points than the announced " + std::to_string(stats_.points));
  }
  for (int i = 0; i < n; ++i) {
    scan_.points_scanner.emplace_back(chunk.x_m(i), chunk.y_m(i), chunk.z_m(i));
    scan_.row.push_back(chunk.row(i));
    scan_.col.push_back(chunk.col(i));
    if (stats_.has_intensity) scan_.intensity.push_back(chunk.intensity(i));
    if (stats_.has_time) scan_.time_offset_s.push_back(chunk.time_offset_s(i));
  }
  ++next_index_;
  return Status::Ok();
}

Result<Scan> ScanAssembler::Finish() {
  if (!have_stats_) return DataLoss("scan stream: no chunk received");
  if (next_index_ != chunk_count_) {
    return DataLoss("scan " + std::to_string(stats_.scan_id) + ": received " +
                    std::to_string(next_index_) + " of " + std::to_string(chunk_count_) +
                    " chunks");
  }
  if (static_cast<int64_t>(scan_.size()) != stats_.points) {
    return DataLoss("scan " + std::to_string(stats_.scan_id) + ": received " +
                    std::to_string(scan_.size()) + " of " + std::to_string(stats_.points) +
                    " points");
  }
  const uint32_t crc = ScanPointsCrc32(scan_);
  if (crc != stats_.points_crc32) {
    return DataLoss("scan " + std::to_string(stats_.scan_id) + ": CRC-32 " + std::to_string(crc) +
                    " != announced " + std::to_string(stats_.points_crc32));
  }
  TM_RETURN_IF_ERROR(scan_.Validate());
  have_stats_ = false;
  return std::move(scan_);
}

}  // namespace terramesh::proto
