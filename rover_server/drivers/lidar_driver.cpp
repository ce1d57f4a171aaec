#include "rover_server/drivers/lidar_driver.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/io/scan_io.hpp"
#include "common/sim/lidar.hpp"

namespace terramesh::rover {

SimLidarDriver::SimLidarDriver(std::unique_ptr<sim::LidarSimulator> simulator)
    : simulator_(std::move(simulator)) {
  TM_CHECK(simulator_ != nullptr);
}

SimLidarDriver::~SimLidarDriver() = default;

Result<Scan> SimLidarDriver::Acquire(const Pose3& T_map_base, uint64_t seed,
                                     const std::function<bool(double)>& progress) {
  // T_map_scanner = T_map_base * T_base_scanner (docs/frames.md).
  return simulator_->Acquire(T_map_base * simulator_->config().T_base_scanner, seed, progress);
}

Pose3 SimLidarDriver::T_base_scanner() const { return simulator_->config().T_base_scanner; }

std::string SimLidarDriver::Describe() const { return "simulated ILRIS-3D (ray cast)"; }

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

Result<std::unique_ptr<ScanFolder>> ScanFolder::Open(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return NotFound("--scans " + dir.string() + ": not a folder");
  }
  std::unique_ptr<ScanFolder> out(new ScanFolder());
  out->dir_ = dir;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string ext = Lower(entry.path().extension().string());
    if (entry.is_regular_file() && (ext == ".ply" || ext == ".xyz")) {
      out->files_.push_back(entry.path());
    }
  }
  std::sort(out->files_.begin(), out->files_.end());
  if (out->files_.empty()) {
    return InvalidArgument("--scans " + dir.string() + ": no .ply or .xyz scan files");
  }
  const std::filesystem::path poses = dir / "poses.txt";
  if (std::filesystem::exists(poses, ec)) {
    std::ifstream in(poses);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      std::string name;
      fields >> name;
      Eigen::Matrix4d m;
      bool good = true;
      for (int i = 0; i < 16 && good; ++i) {
        good = static_cast<bool>(fields >> m(i / 4, i % 4)) && std::isfinite(m(i / 4, i % 4));
      }
      const Eigen::Matrix3d R = m.block<3, 3>(0, 0);
      if (!good || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
          R.determinant() < 0.0 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) {
        return InvalidArgument(poses.string() + ": line " + std::to_string(number) +
                               ": expected 'FILE' and a 4x4 rigid transform (16 numbers)");
      }
      Pose3 T = Pose3::Identity();
      T.matrix() = m;
      out->poses_[name] = T;
    }
  }
  return out;
}

Result<Scan> ScanFolder::Load(size_t index, const Pose3& T_map_scanner_passing) {
  TM_CHECK(index < files_.size()) << index << " " << files_.size();
  const std::filesystem::path& file = files_[index];
  auto scan = io::ReadScan(file);
  if (!scan.ok()) return scan.error();
  if (auto it = poses_.find(file.filename().string()); it != poses_.end()) {
    scan->T_map_scanner_estimated = it->second;
    scan->T_map_scanner_true = it->second;
  } else if (!scan->T_map_scanner_true &&
             scan->T_map_scanner_estimated.matrix() == Pose3::Identity().matrix()) {
    scan->T_map_scanner_estimated = T_map_scanner_passing;  // the file has no pose
  }
  scan->source = file.string();
  return scan;
}

ReplayLidarDriver::ReplayLidarDriver(std::unique_ptr<ScanSource> source,
                                     const Pose3& T_base_scanner)
    : source_(std::move(source)), T_base_scanner_(T_base_scanner) {
  TM_CHECK(source_ != nullptr);
}

Result<std::unique_ptr<ReplayLidarDriver>> ReplayLidarDriver::Open(const std::filesystem::path& dir,
                                                                   const Pose3& T_base_scanner) {
  auto folder = ScanFolder::Open(dir);
  if (!folder.ok()) return folder.error();
  return std::make_unique<ReplayLidarDriver>(std::move(folder).value(), T_base_scanner);
}

Result<Scan> ReplayLidarDriver::Acquire(const Pose3& T_map_base, uint64_t /*seed*/,
                                        const std::function<bool(double)>& progress) {
  auto scan = [&]() -> Result<Scan> {
    std::lock_guard lock(mutex_);
    if (next_ >= source_->size()) {
      return OutOfRange("replay " + source_->Describe() + ": all " +
                        std::to_string(source_->size()) + " scans replayed");
    }
    auto loaded = source_->Load(next_++, T_map_base * T_base_scanner_);
    if (!loaded.ok()) last_error_ = loaded.error().message;
    return loaded;
  }();
  if (!scan.ok()) return scan.error();
  if (progress && !progress(1.0)) return FailedPrecondition("replay: cancelled");
  return scan;
}

std::string ReplayLidarDriver::Describe() const {
  return "replay " + source_->Describe() + " (" + std::to_string(source_->size()) + " scans)";
}

DriverHealth ReplayLidarDriver::Health() const {
  std::lock_guard lock(mutex_);
  DriverHealth h;
  h.name = "lidar";
  h.device = "replay " + source_->Describe();
  h.good_frames = static_cast<int64_t>(next_);
  h.status = last_error_.empty() ? DriverStatus::kOk : DriverStatus::kError;
  h.message = last_error_;
  return h;
}

}  // namespace terramesh::rover
