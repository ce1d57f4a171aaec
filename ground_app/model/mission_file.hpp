// A mission file (docs/operator-guide.md, "Mission files"): YAML naming the goals, the cost
// function and its parameters, the approval policy, the limits on segments and time, where to
// archive and the rover server. Parsed and validated once, at the boundary: every error names the
// file, the line and the field ("demo.yaml:12: approval.policy: 'maybe' is not one of auto, ask,
// reject"); an unknown key is an error too (a typo must not silently fall back to a default).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/core/error.hpp"

namespace terramesh::ground {

enum class ApprovalPolicy {
  kAuto,    // approve a segment within max_slope and max_length; reject (and replan) otherwise
  kAsk,     // show the segment and wait for a human to type `approve` or `reject`
  kReject,  // reject every segment (a dry run: plan, archive, drive nothing)
  // The two-person rule: plan under it and wait for another operator (another identity, on
  // another console or client) to approve or reject each segment before driving it.
  kSecondOperator,
};
std::string_view ToString(ApprovalPolicy policy);

struct GoalSpec {
  double x_m = 0.0, y_m = 0.0;  // map frame
  double tolerance_m = 1.5;     // reached when the rover's estimate is this close (plan plane)
  int line = 0;                 // where it is in the file
};

struct CostParameterSpec {
  std::string name;
  double value = 0.0;
  int line = 0;
};

struct ApprovalSpec {
  ApprovalPolicy policy = ApprovalPolicy::kAuto;
  // The identity the mission must run as (the rover's name for this ground station's
  // credentials); empty: any. Names are never asserted: the rover takes them from the link.
  std::string operator_name;
  double max_slope_deg = 20.0;  // auto: steepest face under the segment
  double max_length_m = 30.0;   // auto: segment length
  double valid_for_s = 600.0;   // how long the rover honours an approval
  double wait_s = 600.0;        // second_operator: how long to wait for the other's decision
};

struct MissionLimits {
  int32_t max_segments = 20;      // segments driven, over all goals
  double max_time_s = 3600.0;     // wall time of the run (a resumed run continues the clock)
  int32_t max_replans = 40;       // PlanPath calls
  int32_t max_link_retries = 20;  // reconnections after a lost link or a server restart
  double link_retry_s = 1.0;      // wait between reconnection attempts
};

struct MissionSpec {
  std::string path;  // the file as given
  std::string text;  // its contents (archived with the mission)
  std::string hash;  // FNV-1a 64 of text, hex: a resumed run finds its mission by it
  std::string name;
  std::string server;   // HOST:PORT; --server overrides; empty: 127.0.0.1:50051
  std::string archive;  // FILE.db, relative to the current directory; --archive overrides
  std::string picture;  // PNG of the traverse; empty: the archive's path with .png
  std::vector<GoalSpec> goals;
  std::string cost_function = "distance_slope";
  int cost_function_line = 0;
  std::vector<CostParameterSpec> cost_parameters;
  double segment_min_length_m = 20.0;
  double segment_max_length_m = 30.0;
  ApprovalSpec approval;
  MissionLimits limits;
  uint64_t noise_seed = 0;  // of the simulated scans; 0: the rover derives them
  bool localize = true;     // scan-to-map after every scan
};

// Reads and validates a mission file. InvalidArgument naming "FILE:LINE: field: problem", or
// NotFound for a missing file.
Result<MissionSpec> LoadMissionFile(const std::filesystem::path& path);
// The same from text; `name` stands for the file in messages.
Result<MissionSpec> ParseMission(const std::string& text, const std::string& name);

// FNV-1a 64-bit of the bytes, as 16 hex digits.
std::string Fnv1aHex(std::string_view bytes);

}  // namespace terramesh::ground
