// What is known of a scan without its points: what the rover reports when it takes one, what
// the archive lists and the API sends (docs/api.md, docs/archive.md), and the CRC-32 of its
// points that the rover, the API's chunks and the archive check.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/core/pose.hpp"
#include "common/core/scan.hpp"
#include "common/core/time.hpp"

namespace terramesh {

struct ScanStats {
  int64_t scan_id = -1;  // the id of the scan where it was kept (rover or archive)
  int64_t points = 0;    // valid returns
  ScanGrid grid;
  double acquisition_duration_s = 0.0;
  Time stamp{};
  std::optional<Pose3> T_map_scanner_true;
  Pose3 T_map_scanner_estimated = Pose3::Identity();
  std::string source;
  bool has_intensity = false;
  bool has_time = false;
  // CRC-32 of the points in the API's byte order (docs/api.md, proto/convert); 0 = not computed.
  uint32_t points_crc32 = 0;
};

// CRC-32 (zlib, IEEE 802.3) of the points: x, y, z (float64 LE), row, col (int32 LE), then
// intensity (float32 LE) and time offset (float64 LE) when the scan carries them (the byte order
// documented in mapping.proto).
uint32_t ScanPointsCrc32(const Scan& scan);

// The stats of a scan; points_crc32 is left 0 (StatsWithCrc computes it).
inline ScanStats StatsOf(const Scan& scan) {
  ScanStats s;
  s.scan_id = scan.id;
  s.points = static_cast<int64_t>(scan.size());
  s.grid = scan.grid;
  s.acquisition_duration_s = scan.acquisition_duration_s;
  s.stamp = scan.stamp;
  s.T_map_scanner_true = scan.T_map_scanner_true;
  s.T_map_scanner_estimated = scan.T_map_scanner_estimated;
  s.source = scan.source;
  s.has_intensity = scan.has_intensity();
  s.has_time = scan.has_time();
  return s;
}

// StatsOf(scan) with points_crc32 filled in.
ScanStats StatsWithCrc(const Scan& scan);

}  // namespace terramesh
