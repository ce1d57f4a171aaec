// Localisation health the rover acts on (docs/localization.md §Health policy): a localisation older
// than a distance driven, or a last fix whose weakest direction is too uncertain, blocks approval
// of new segments until the rover localises again.
#pragma once

#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/pose.hpp"

namespace terramesh::localization {

struct HealthPolicyConfig {
  // The odometry drifts 1-2 % of the distance driven (docs/estimation.md): 35 m tolerates one
  // missed fix over a 20-30 m segment, not two.
  double max_distance_since_fix_m = 35.0;
  // The last fix's weakest direction (FixVerdict::position_sigma_m, yaw_sigma_rad): a fix that
  // leaves the position more uncertain than this in some direction does not count as one.
  double max_position_sigma_m = 0.5;
  double max_yaw_sigma_rad = DegToRad(3.0);

  // Names the first bad field ("HealthPolicyConfig.max_position_sigma_m: -1 must be > 0").
  Status Validate() const;
};

struct LocalizationHealth {
  bool ok = true;      // new segments may be approved
  std::string reason;  // why not, with the values and the limit's name; empty when ok
  double distance_since_fix_m = 0.0;  // odometry distance since the last applied fix
  double fix_position_sigma_m = 0.0;  // the last applied fix's weakest direction
  double fix_yaw_sigma_rad = 0.0;
  std::vector<std::string> free_axes;  // what the last fix left to the odometry ("x", "yaw", ...)
  HealthPolicyConfig policy;           // the limits judged against
};

// The policy's verdict on the current localisation. TM_CHECKs policy.Validate().
LocalizationHealth JudgeLocalizationHealth(double distance_since_fix_m, double fix_position_sigma_m,
                                           double fix_yaw_sigma_rad,
                                           std::vector<std::string> free_axes,
                                           const HealthPolicyConfig& policy);

}  // namespace terramesh::localization
