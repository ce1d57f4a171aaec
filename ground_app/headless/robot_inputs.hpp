// What the robot-log commands share (import, archive export log, estimate --robot, evaluate):
// the robot file with --topic overrides, a log from a bag or from the archive, and the pictures of
// tracks (docs/operator-guide.md, "Robot logs").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"
#include "common/estimation/imu_log.hpp"
#include "common/estimation/robot_config.hpp"
#include "common/estimation/track_estimator.hpp"
#include "common/estimation/trajectory_eval.hpp"

namespace terramesh::ground {

// The robot file (empty path: the simulated rover's defaults, RobotConfig{}) with the overrides.
Result<estimation::RobotConfig> LoadRobot(const std::string& path,
                                          const std::vector<std::string>& topic_overrides);
// The bag through the importer, with the robot's topics; mountings from tf resolved.
Result<RobotLog> ReadBagForRobot(const std::string& bag, estimation::RobotConfig& robot);
// An imported mission's log from the archive (opened read-only).
Result<RobotLog> LoadArchivedLog(const std::string& archive, int64_t mission_id, bool with_clouds);

// {"topic", "type", "role", "messages", "imported", "first_stamp_ns", "last_stamp_ns",
//  "duration_s", "rate_hz", "non_monotone_stamps", "frame_ids", "bytes"} per topic.
nlohmann::json TopicsJson(const RobotLog& log);
// The covariances kept, from each stream's first message (diagonals).
nlohmann::json CovariancesJson(const RobotLog& log);

// The estimate's gate report: counts, windows, time held, and what the detector did.
nlohmann::json GatingJson(const estimation::TrackEstimate& est);

struct TrackPictureExtras {
  std::vector<estimation::TrackPoint> wheel_odometry;  // the robot's own odometry pose
  std::vector<estimation::TrackPoint> gps;
  std::string title;
};
// The estimated track with its gates marked (gravity gated, disturbance windows, stops), the
// dead reckoning and (v, ω) odometry beside it, and the extras.
Status WriteTrackPicture(const std::filesystem::path& png, const estimation::TrackEstimate& est,
                         const TrackPictureExtras& extras);
// Both tracks of an evaluation after the 2-D alignment.
Status WriteEvaluationPicture(const std::filesystem::path& png,
                              const estimation::TrajectoryEvaluation& ev, const std::string& title);

}  // namespace terramesh::ground
