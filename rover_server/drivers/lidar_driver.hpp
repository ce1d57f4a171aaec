// The rover's LIDAR as a narrow interface (STYLE.md habit 3): the ray-cast simulator on the
// simulated world (the default) and a replay of recorded scans from a folder (--scans DIR) or
// from an archived mission (--replay ARCHIVE, archive_scans.hpp).
// docs/api.md, "Drivers".
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"
#include "common/core/scan.hpp"
#include "rover_server/drivers/driver_health.hpp"

namespace terramesh::sim {
struct World;
class LidarSimulator;
}  // namespace terramesh::sim

namespace terramesh::rover {

class LidarDriver {
 public:
  virtual ~LidarDriver() = default;
  // One static scan. T_map_base: where the simulator scans from (its truth; a real device
  // ignores it). progress(fraction) is called at least once per row; returning false cancels the
  // scan (an Error). `seed` drives simulated noise. The rover sets the scan's estimated pose.
  virtual Result<Scan> Acquire(const Pose3& T_map_base, uint64_t seed,
                               const std::function<bool(double)>& progress) = 0;
  virtual Pose3 T_base_scanner() const = 0;
  virtual std::string Describe() const = 0;
  // True when the scans carry their own recorded poses (a replay): the rover keeps them instead
  // of stamping its estimate.
  virtual bool RecordedPoses() const { return false; }
  virtual DriverHealth Health() const {
    DriverHealth h;
    h.name = "lidar";
    h.status = DriverStatus::kOk;
    h.device = Describe();
    return h;
  }
};

// The ray-cast LIDAR on the simulated world. The world must outlive the driver.
class SimLidarDriver final : public LidarDriver {
 public:
  explicit SimLidarDriver(std::unique_ptr<sim::LidarSimulator> simulator);
  ~SimLidarDriver() override;
  Result<Scan> Acquire(const Pose3& T_map_base, uint64_t seed,
                       const std::function<bool(double)>& progress) override;
  Pose3 T_base_scanner() const override;
  std::string Describe() const override;

 private:
  std::unique_ptr<sim::LidarSimulator> simulator_;
};

// Where replayed scans come from, in their order: a folder of scan files (ScanFolder, --scans) or
// a mission of a ground archive (ArchiveScans, archive_scans.hpp, --replay).
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  virtual size_t size() const = 0;
  // What the replay names in Describe, Health and its errors ("DIR", "archive FILE mission N").
  virtual std::string Describe() const = 0;
  // Scan `index` (< size()) with its recorded poses and `source` set. A scan without a recorded
  // pose stands at T_map_scanner_passing (where the rover passes).
  virtual Result<Scan> Load(size_t index, const Pose3& T_map_scanner_passing) = 0;
};

// Recorded scans from a folder, in file-name order (docs/api.md, "--scans"): *.ply / *.xyz read by
// common/io. A scan's poses come from its `terramesh T_map_scanner_*` header comments, or from
// `poses.txt` in the folder (lines "FILE r00 r01 ... r33": T_map_scanner, 16 numbers row-major),
// which wins when both exist. Without either, the scan stands where the rover passes.
class ScanFolder final : public ScanSource {
 public:
  // NotFound for a missing folder, InvalidArgument for a folder with no scan files or a bad
  // poses.txt line (naming the line).
  static Result<std::unique_ptr<ScanFolder>> Open(const std::filesystem::path& dir);
  size_t size() const override { return files_.size(); }
  std::string Describe() const override { return dir_.string(); }
  Result<Scan> Load(size_t index, const Pose3& T_map_scanner_passing) override;

 private:
  ScanFolder() = default;
  std::filesystem::path dir_;
  std::vector<std::filesystem::path> files_;
  std::map<std::string, Pose3> poses_;  // by file name, from poses.txt
};

// A replay of recorded scans, one per Acquire, in the source's order; each keeps its recorded
// pose as the estimate. After the last one: OutOfRange ("replay DIR: all 3 scans replayed").
class ReplayLidarDriver final : public LidarDriver {
 public:
  ReplayLidarDriver(std::unique_ptr<ScanSource> source, const Pose3& T_base_scanner);
  // The replay of a folder (ScanFolder::Open's errors).
  static Result<std::unique_ptr<ReplayLidarDriver>> Open(const std::filesystem::path& dir,
                                                         const Pose3& T_base_scanner);
  Result<Scan> Acquire(const Pose3& T_map_base, uint64_t seed,
                       const std::function<bool(double)>& progress) override;
  Pose3 T_base_scanner() const override { return T_base_scanner_; }
  std::string Describe() const override;
  DriverHealth Health() const override;
  bool RecordedPoses() const override { return true; }
  size_t file_count() const { return source_->size(); }

 private:
  std::unique_ptr<ScanSource> source_;  // used under mutex_
  Pose3 T_base_scanner_ = Pose3::Identity();
  mutable std::mutex mutex_;
  size_t next_ = 0;
  std::string last_error_;
};

}  // namespace terramesh::rover
