#include "ground_app/headless/command_context.hpp"

#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace terramesh::ground {

void CommandContext::EmitJson(const nlohmann::json& value) const {
  *out << value.dump() << std::endl;
}

void CommandContext::Progress(bool json, double fraction, std::string_view stage) const {
  if (json) {
    EmitJson({{"progress", fraction}, {"stage", stage}});
  } else if (err_is_terminal) {
    *err << "\r" << stage << " " << std::fixed << std::setprecision(0) << 100.0 * fraction
         << " %   " << std::flush;
  }
}

void CommandContext::EndProgress(bool json) const {
  if (!json && err_is_terminal) *err << "\n";
}

ExitCode CommandContext::Fail(bool json, ExitCode code, const Error& error) {
  *err << "ground_app: " << error.message << "\n";
  if (json) {
    EmitJson(
        {{"error", {{"code", std::string(ToString(error.code))}, {"message", error.message}}}});
  }
  exit_code = code;
  return code;
}

ExitCode ExitCodeFor(const Error& error) {
  switch (error.code) {
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kNotFound:
    case ErrorCode::kOutOfRange:
    case ErrorCode::kAlreadyExists:
      return ExitCode::kBadInput;
    case ErrorCode::kUnauthenticated:
    case ErrorCode::kPermissionDenied:
      return ExitCode::kRefused;
    default:
      return ExitCode::kFailure;
  }
}

Result<std::array<double, 3>> ParsePose2D(const std::string& text, const std::string& flag) {
  std::array<double, 3> v{};
  std::stringstream in(text);
  std::string part;
  for (int i = 0; i < 3; ++i) {
    if (!std::getline(in, part, ',')) {
      return InvalidArgument(flag + ": '" + text + "' is not x,y,yaw (m, m, deg)");
    }
    size_t used = 0;
    try {
      v[static_cast<size_t>(i)] = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(v[static_cast<size_t>(i)])) {
      return InvalidArgument(flag + ": '" + part + "' is not a number (in '" + text + "')");
    }
  }
  if (std::getline(in, part))
    return InvalidArgument(flag + ": '" + text + "' has more than 3 values");
  return v;
}

}  // namespace terramesh::ground
