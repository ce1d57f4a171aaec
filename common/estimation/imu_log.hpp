// CSV logs for `ground_app estimate` (docs/estimation.md §6). Every file has a header row; columns
// are found by name, extra columns are ignored, and a missing column, a short row or a bad number
// is an InvalidArgument naming the file, the line and the column.
//
// IMU.csv    t_s, gyr_x_radps, gyr_y_radps, gyr_z_radps, acc_x_mps2, acc_y_mps2, acc_z_mps2
//            optional: heading_rad (a compass; nan = no reading on that row)
//            optional: ref_qw, ref_qx, ref_qy, ref_qz (a reference, q_map_body; nan allowed)
//            optional: movement (0/1: the samples BROAD's error metrics use)
//            optional: ori_qw, ori_qx, ori_qy, ori_qz (the IMU's own orientation output,
//            q_world_imu; nan where absent)
// WHEELS.csv t_s, v_mps, omega_radps (body frame)
// EST.csv    t_s, qw, qx, qy, qz [, x_m, y_m, z_m]
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "common/core/error.hpp"
#include "common/estimation/sensor_readings.hpp"
#include "common/estimation/track_estimator.hpp"

namespace terramesh::estimation {

struct ImuLog {
  std::vector<ImuReading> imu;
  bool has_heading = false;
  std::vector<double> heading_rad;  // per row when has_heading; NaN where absent
  bool has_reference = false;
  std::vector<Eigen::Quaterniond> reference;  // per row when has_reference; NaN where absent
  bool has_movement = false;
  std::vector<bool> movement;  // per row when has_movement
  bool has_orientation = false;
  std::vector<Eigen::Quaterniond> orientation;  // per row when has_orientation; NaN where absent
};

Result<ImuLog> ParseImuCsv(std::istream& in, std::string_view source_name);
Result<ImuLog> ReadImuCsv(const std::filesystem::path& path);

Result<std::vector<WheelReading>> ParseWheelCsv(std::istream& in, std::string_view source_name);
Result<std::vector<WheelReading>> ReadWheelCsv(const std::filesystem::path& path);

struct EstimateRow {
  double t_s = 0.0;
  Eigen::Quaterniond q_map_body = Eigen::Quaterniond::Identity();
  std::optional<Eigen::Vector3d> p_map;
};
// Writes the position columns when every row has a position.
Status WriteEstimateCsv(const std::filesystem::path& path, const std::vector<EstimateRow>& rows);

// The estimator's inputs from a parsed IMU log: the IMU rows (with their orientation output when
// the log has one), the heading column as compass readings.
SensorStreams StreamsFromImuLog(const ImuLog& log, const std::vector<WheelReading>& wheels);

// A track: t_s, x_m, y_m, z_m [, qw, qx, qy, qz] (GPS fixes in ENU, a reference, the wheel
// odometry's own pose, or an estimate: EST.csv has the same columns).
struct TrackPoint {
  double t_s = 0.0;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  std::optional<Eigen::Quaterniond> q;  // when the source has an orientation
};

// CSVs written with 17 significant digits (read back bit for bit). IMU.csv in the IMU's frame,
// with ori_q* columns when any sample has an orientation.
Status WriteImuInputsCsv(const std::filesystem::path& path, const std::vector<ImuInput>& imu);
Status WriteWheelCsv(const std::filesystem::path& path, const std::vector<WheelReading>& wheels);
// The quaternion columns when every point has one.
Status WriteTrackCsv(const std::filesystem::path& path, const std::vector<TrackPoint>& track);
Result<std::vector<TrackPoint>> ParseTrackCsv(std::istream& in, std::string_view source_name);
Result<std::vector<TrackPoint>> ReadTrackCsv(const std::filesystem::path& path);

}  // namespace terramesh::estimation
