#include "common/core/scan_stats.hpp"

#include <bit>
#include <cstring>
#include <vector>

#include <zlib.h>

static_assert(std::endian::native == std::endian::little,
              "ScanPointsCrc32 writes the host's bytes: a big-endian host needs byte swaps");

namespace terramesh {
namespace {

template <class T>
void Append(std::vector<unsigned char>& buf, T v) {
  const size_t at = buf.size();
  buf.resize(at + sizeof(T));
  std::memcpy(buf.data() + at, &v, sizeof(T));
}

}  // namespace

uint32_t ScanPointsCrc32(const Scan& scan) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<unsigned char> buf;
  constexpr size_t kBlock = 4096;
  buf.reserve(kBlock * 48);
  const size_t n = scan.size();
  for (size_t begin = 0; begin < n; begin += kBlock) {
    buf.clear();
    const size_t end = std::min(n, begin + kBlock);
    for (size_t i = begin; i < end; ++i) {
      Append(buf, scan.points_scanner[i].x());
      Append(buf, scan.points_scanner[i].y());
      Append(buf, scan.points_scanner[i].z());
      Append(buf, scan.row[i]);
      Append(buf, scan.col[i]);
      if (scan.has_intensity()) Append(buf, scan.intensity[i]);
      if (scan.has_time()) Append(buf, scan.time_offset_s[i]);
    }
    crc = crc32(crc, buf.data(), static_cast<uInt>(buf.size()));
  }
  return static_cast<uint32_t>(crc);
}

ScanStats StatsWithCrc(const Scan& scan) {
  ScanStats stats = StatsOf(scan);
  stats.points_crc32 = ScanPointsCrc32(scan);
  return stats;
}

}  // namespace terramesh
