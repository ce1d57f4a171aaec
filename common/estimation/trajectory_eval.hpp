// Trajectory evaluation (docs/estimation.md §8), the metrics of the robotics community (evo's APE
// and RPE; Sturm et al. 2012; Zhang & Scaramuzza 2018): the estimate is sampled at the reference's
// times (linear interpolation, slerp for the attitude), rigidly aligned to it by Umeyama's
// least-squares fit without scale (Umeyama 1991, eqs. 40-42) in 2-D (x, y; a rotation about z)
// and in 3-D, and compared:
//   ATE  = √(mean ‖R p_est,i + t − p_ref,i‖²)                       (absolute trajectory error)
//   RPE(d) over pairs (i, j) whose reference path length from i to j first reaches d:
//          e_ij = ‖R_2D (p_est,j − p_est,i) − (p_ref,j − p_ref,i)‖ (x, y), RMS and % of d
//   final error = ‖aligned p_est,N − p_ref,N‖ (2-D) as % of the reference path length
//   heading error: yaw_est + θ_align − yaw_ref when both carry an attitude, else the course (the
//          direction of travel over ≥ heading_step_m) of the aligned estimate against the
//          reference's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/estimation/imu_log.hpp"

namespace terramesh::estimation {

struct EvaluationOptions {
  double max_gap_s = 0.5;  // a reference time farther than this from any two estimate samples
                           // bracketing it is not matched
  std::vector<double> rpe_distances_m = {10.0, 100.0};
  double heading_step_m = 1.0;
};

struct RigidAlignment {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;  // of R about z (2-D)
};

struct AteStats {
  RigidAlignment alignment;
  double rmse_m = 0.0, mean_m = 0.0, median_m = 0.0, max_m = 0.0;
};

struct RpeStats {
  double distance_m = 0.0;
  int64_t pairs = 0;  // 0: the track is shorter than distance_m
  double rmse_m = 0.0, mean_m = 0.0, max_m = 0.0;
  double rmse_percent = 0.0;  // of distance_m
};

struct TrajectoryEvaluation {
  int64_t reference_points = 0;
  int64_t matched = 0;
  double duration_s = 0.0;
  double distance_m = 0.0;  // reference path length over the matched points (x, y, z)
  AteStats ate_2d, ate_3d;
  std::vector<RpeStats> rpe;
  double final_error_m = 0.0;
  double final_error_percent = 0.0;
  std::string heading_reference;  // "attitude" or "course"
  int64_t heading_samples = 0;
  double heading_rmse_deg = 0.0, heading_max_deg = 0.0;
  // For pictures: the matched reference and the estimate after the 2-D alignment.
  std::vector<Eigen::Vector3d> reference_m, estimate_aligned_m;
};

// At least 3 matched points are needed; errors name what is missing.
Result<TrajectoryEvaluation> EvaluateTrajectory(const std::vector<TrackPoint>& estimate,
                                                const std::vector<TrackPoint>& reference,
                                                const EvaluationOptions& options = {});

// Umeyama's rigid fit (no scale) of src onto dst: dst ≈ R src + t. dims: 2 (x, y) or 3.
RigidAlignment UmeyamaAlign(const std::vector<Eigen::Vector3d>& src,
                            const std::vector<Eigen::Vector3d>& dst, int dims);

}  // namespace terramesh::estimation
