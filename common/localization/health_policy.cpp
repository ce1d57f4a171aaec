#include "common/localization/health_policy.hpp"

#include <cmath>
#include <cstdio>

namespace terramesh::localization {
namespace {

std::string Fixed(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

}  // namespace

Status HealthPolicyConfig::Validate() const {
  const std::pair<const char*, double> fields[] = {
      {"max_distance_since_fix_m", max_distance_since_fix_m},
      {"max_position_sigma_m", max_position_sigma_m},
      {"max_yaw_sigma_rad", max_yaw_sigma_rad}};
  for (const auto& [name, value] : fields) {
    if (!std::isfinite(value) || !(value > 0.0)) {
      return InvalidArgument(std::string("HealthPolicyConfig.") + name + ": " +
                             std::to_string(value) + " must be > 0");
    }
  }
  return Status::Ok();
}

LocalizationHealth JudgeLocalizationHealth(double distance_since_fix_m, double fix_position_sigma_m,
                                           double fix_yaw_sigma_rad,
                                           std::vector<std::string> free_axes,
                                           const HealthPolicyConfig& policy) {
  TM_CHECK(policy.Validate().ok()) << policy.Validate().error().message;
  LocalizationHealth h;
  h.distance_since_fix_m = distance_since_fix_m;
  h.fix_position_sigma_m = fix_position_sigma_m;
  h.fix_yaw_sigma_rad = fix_yaw_sigma_rad;
  h.free_axes = std::move(free_axes);
  h.policy = policy;
  if (distance_since_fix_m > policy.max_distance_since_fix_m) {
    h.reason = "localisation is " + Fixed(distance_since_fix_m, 1) +
               " m old (max_distance_since_fix_m " + Fixed(policy.max_distance_since_fix_m, 1) +
               " m)";
  } else if (fix_position_sigma_m > policy.max_position_sigma_m) {
    h.reason = "the last fix's weakest direction has sigma " + Fixed(fix_position_sigma_m, 3) +
               " m (max_position_sigma_m " + Fixed(policy.max_position_sigma_m, 3) + " m)";
  } else if (fix_yaw_sigma_rad > policy.max_yaw_sigma_rad) {
    h.reason = "the last fix's yaw sigma is " + Fixed(RadToDeg(fix_yaw_sigma_rad), 2) +
               " deg (max_yaw_sigma_rad " + Fixed(RadToDeg(policy.max_yaw_sigma_rad), 2) + " deg)";
  }
  h.ok = h.reason.empty();
  return h;
}

}  // namespace terramesh::localization
