// A scan as a stream of ScanChunk messages, each under gRPC's default 4 MiB limit, and back
// (docs/api.md, "GetScan"). The CRC-32 covers every point in the byte order documented in
// mapping.proto, so a client verifies the whole scan it reassembled.
#pragma once

#include <cstdint>

#include "common/core/error.hpp"
#include "common/core/scan.hpp"
#include "common/core/scan_stats.hpp"
#include "terramesh/v1/mapping.pb.h"

namespace terramesh::proto {

inline constexpr int32_t kDefaultPointsPerChunk = 32768;
inline constexpr int32_t kMaxPointsPerChunk = 65536;

// The CRC-32 of the points (ScanPointsCrc32, StatsWithCrc) is common/core/scan_stats.hpp's.

// Points per chunk for a requested value (0 = default); an error for < 0 or > kMaxPointsPerChunk.
Result<int32_t> ResolvePointsPerChunk(int32_t requested);
// Chunks needed for `points` points (at least 1: an empty scan is one chunk with its stats).
int32_t ChunkCount(int64_t points, int32_t points_per_chunk);
// Chunk `index` of the scan; chunk 0 also carries `stats`.
void FillScanChunk(const Scan& scan, const ScanStats& stats, int32_t index,
                   int32_t points_per_chunk, v1::ScanChunk* out);

// Reassembles a scan from its chunks, in order. Finish() checks the chunk count, the point
// count and the CRC-32 against the first chunk's stats.
class ScanAssembler {
 public:
  Status Add(const v1::ScanChunk& chunk);
  Result<Scan> Finish();
  int32_t chunks_received() const { return next_index_; }

 private:
  bool have_stats_ = false;
  ScanStats stats_;
  Scan scan_;
  int32_t next_index_ = 0;
  int32_t chunk_count_ = 0;
};

}  // namespace terramesh::proto
