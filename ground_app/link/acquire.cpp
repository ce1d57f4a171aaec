#include "ground_app/link/acquire.hpp"

#include <chrono>

namespace terramesh::ground {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Result<AcquireAndArchiveResult> AcquireAndArchive(
    RoverLink& link, db::Archive& archive, const LeaseToken& lease, uint64_t noise_seed,
    const std::function<bool(const ProgressEvent&)>& on_progress) {
  const auto progress = [&](const ProgressEvent& e) { return !on_progress || on_progress(e); };
  AcquireAndArchiveResult out;
  const auto t0 = std::chrono::steady_clock::now();
  auto report = link.AcquireScan(lease, noise_seed, progress);
  if (!report.ok()) return report.error();
  out.report = *report;
  out.acquire_s = SecondsSince(t0);

  const auto t1 = std::chrono::steady_clock::now();
  if (!progress({0.0, "fetching", SecondsSince(t0)})) {
    return FailedPrecondition("cancelled before fetching scan " +
                              std::to_string(report->stats.scan_id));
  }
  auto fetched = link.GetScan(report->stats.scan_id);
  if (!fetched.ok()) return fetched.error();
  out.fetch_s = SecondsSince(t1);
  out.chunks = fetched->chunks;
  out.points = static_cast<int64_t>(fetched->scan.size());
  if (fetched->stats.points_crc32 != report->stats.points_crc32 ||
      out.points != report->stats.points) {
    return DataLoss("scan " + std::to_string(report->stats.scan_id) + " on " + link.address() +
                    ": GetScan returned a different scan than AcquireScan reported");
  }
  progress({1.0, "fetching", SecondsSince(t0)});

  db::ScanOrigin origin;
  origin.origin = link.address();
  origin.rover_scan_id = report->stats.scan_id;
  auto id = archive.AddScan(fetched->scan, origin, report->stats.points_crc32);
  if (!id.ok()) return id.error();
  out.archive_id = *id;
  progress({1.0, "archiving", SecondsSince(t0)});
  return out;
}

}  // namespace terramesh::ground
