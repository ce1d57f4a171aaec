// What every headless command shares (docs/operator-guide.md, "Headless commands"): where output
// goes, the exit code, machine-readable output with --json (one JSON object per line on stdout:
// NDJSON {"progress": f, "stage": s} events, then the result), and human progress on stderr
// only when stderr is a terminal.
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/core/error.hpp"

namespace terramesh::ground {

// Exit codes scripts branch on (docs/operator-guide.md).
enum class ExitCode : int {
  kOk = 0,
  kFailure = 1,   // the command ran and failed: rover unreachable, scan lost, I/O error
  kBadInput = 2,  // bad usage or input: a bad flag or value, a missing/foreign/damaged file
  kRefused =
      3,  // the rover refused the credentials or the role (UNAUTHENTICATED, PERMISSION_DENIED)
};

struct CommandContext {
  std::ostream* out = nullptr;  // results (stdout)
  std::ostream* err = nullptr;  // messages (stderr)
  bool err_is_terminal = false;
  ExitCode exit_code = ExitCode::kOk;

  // One JSON value as one line on `out`.
  void EmitJson(const nlohmann::json& value) const;
  // A progress event: NDJSON with `json`, else a rewritten line on stderr when it is a terminal.
  void Progress(bool json, double fraction, std::string_view stage) const;
  // Ends a progress line on the terminal.
  void EndProgress(bool json) const;
  // Records a failure: the message on stderr; with `json` also {"error": {code, message}} on
  // stdout. Returns and stores the exit code.
  ExitCode Fail(bool json, ExitCode code, const Error& error);
};

// The exit code for an error by its kind: bad input (invalid argument, not found, out of range)
// is kBadInput, everything else kFailure.
ExitCode ExitCodeFor(const Error& error);

// "x,y,yaw" (m, m, deg) as given to --pose; `flag` names the flag in the error.
Result<std::array<double, 3>> ParsePose2D(const std::string& text, const std::string& flag);

}  // namespace terramesh::ground
