// Take a scan on the rover, fetch it, verify it and archive it: the ground's first workflow,
// shared by `ground_app scan acquire` and the console.
#pragma once

#include <functional>

#include "common/core/error.hpp"
#include "db/archive.hpp"
#include "ground_app/link/rover_link.hpp"
#include "ground_app/model/rover_reports.hpp"

namespace terramesh::ground {

struct AcquireAndArchiveResult {
  AcquireReport report;     // the rover's final AcquireScan message
  int64_t archive_id = -1;  // the scan's id in the archive
  int64_t points = 0;
  int32_t chunks = 0;      // GetScan chunks received
  double acquire_s = 0.0;  // wall time of AcquireScan, as seen on the ground
  double fetch_s = 0.0;    // wall time of GetScan
};

// Progress: "scanning" fractions from the rover, then "fetching" (0 and 1), then "archiving".
// Returning false from on_progress cancels. The scan is archived only if it arrived whole and
// its CRC-32 matched.
Result<AcquireAndArchiveResult> AcquireAndArchive(
    RoverLink& link, db::Archive& archive, const LeaseToken& lease, uint64_t noise_seed,
    const std::function<bool(const ProgressEvent&)>& on_progress);

}  // namespace terramesh::ground
