// Mission files (docs/operator-guide.md, "Mission files"): a full file reads back every field,
// defaults fill the rest, and every mistake is an error naming the file, the line and the field.
#include "ground_app/model/mission_file.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "tests/support/test_data.hpp"

namespace terramesh::ground {
namespace {

constexpr const char* kFull = R"(name: full
server: 10.0.0.2:6000
archive: a.db
picture: p.png
goals:
  - {x_m: 60, y_m: 40}
  - x_m: 100.5
    y_m: -80
    tolerance_m: 0.5
cost_function: weighted
cost_parameters:
  w_distance: 1.0
  w_slope: 4
segment_length_m: {min: 15, max: 25}
approval:
  policy: ask
  operator: ada
  max_slope_deg: 12.5
  max_length_m: 26
  valid_for_s: 120
limits:
  max_segments: 7
  max_time_s: 900
  max_replans: 9
  max_link_retries: 3
  link_retry_s: 0.5
noise_seed: 42
localize: false
)";

TEST(MissionFileTest, AFullFileReadsBackEveryField) {
  auto m = ParseMission(kFull, "full.yaml");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  EXPECT_EQ(m->name, "full");
  EXPECT_EQ(m->server, "10.0.0.2:6000");
  EXPECT_EQ(m->archive, "a.db");
  EXPECT_EQ(m->picture, "p.png");
  ASSERT_EQ(m->goals.size(), 2u);
  EXPECT_EQ(m->goals[0].x_m, 60.0);
  EXPECT_EQ(m->goals[0].tolerance_m, 1.5);  // the default
  EXPECT_EQ(m->goals[1].y_m, -80.0);
  EXPECT_EQ(m->goals[1].tolerance_m, 0.5);
  EXPECT_EQ(m->goals[1].line, 7);
  EXPECT_EQ(m->cost_function, "weighted");
  ASSERT_EQ(m->cost_parameters.size(), 2u);
  EXPECT_EQ(m->cost_parameters[1].name, "w_slope");
  EXPECT_EQ(m->cost_parameters[1].value, 4.0);
  EXPECT_EQ(m->cost_parameters[1].line, 13);
  EXPECT_EQ(m->segment_min_length_m, 15.0);
  EXPECT_EQ(m->segment_max_length_m, 25.0);
  EXPECT_EQ(m->approval.policy, ApprovalPolicy::kAsk);
  EXPECT_EQ(m->approval.operator_name, "ada");
  EXPECT_EQ(m->approval.max_slope_deg, 12.5);
  EXPECT_EQ(m->approval.max_length_m, 26.0);
  EXPECT_EQ(m->approval.valid_for_s, 120.0);
  EXPECT_EQ(m->limits.max_segments, 7);
  EXPECT_EQ(m->limits.max_time_s, 900.0);
  EXPECT_EQ(m->limits.max_replans, 9);
  EXPECT_EQ(m->limits.max_link_retries, 3);
  EXPECT_EQ(m->limits.link_retry_s, 0.5);
  EXPECT_EQ(m->noise_seed, 42u);
  EXPECT_FALSE(m->localize);
  EXPECT_EQ(m->text, kFull);
  EXPECT_EQ(m->hash, Fnv1aHex(kFull));
  EXPECT_EQ(m->hash.size(), 16u);
}

TEST(MissionFileTest, DefaultsFillWhatIsLeftOut) {
  auto m = ParseMission("name: short\ngoals: [{x_m: 1, y_m: 2}]\n", "short.yaml");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  const MissionSpec defaults;
  EXPECT_EQ(m->cost_function, defaults.cost_function);
  EXPECT_TRUE(m->cost_parameters.empty());
  EXPECT_EQ(m->approval.policy, ApprovalPolicy::kAuto);
  EXPECT_EQ(m->approval.max_slope_deg, defaults.approval.max_slope_deg);
  EXPECT_EQ(m->limits.max_segments, defaults.limits.max_segments);
  EXPECT_EQ(m->segment_max_length_m, 30.0);
  EXPECT_TRUE(m->server.empty());
  EXPECT_TRUE(m->localize);
}

TEST(MissionFileTest, FnvHashHasTheKnownValues) {
  // Published FNV-1a 64 test vectors.
  EXPECT_EQ(Fnv1aHex(""), "cbf29ce484222325");
  EXPECT_EQ(Fnv1aHex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(Fnv1aHex("foobar"), "85944171f73967e8");
}

struct BadCase {
  const char* text;
  const char* expected;  // a substring of the message
};

TEST(MissionFileTest, EveryMistakeNamesTheLineAndTheField) {
  const BadCase cases[] = {
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\napproval:\n  policy: maybe\n",
       "m.yaml:4: approval.policy: 'maybe' is not one of auto, ask, reject"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\nlimits:\n  max_segmnets: 3\n",
       "m.yaml:4: limits.max_segmnets: unknown key"},
      {"name: x\ngoals:\n  - {x_m: 1, y_m: north}\n",
       "m.yaml:3: goals[0].y_m: 'north' is not a number"},
      {"name: x\ngoals:\n  - {x_m: 1}\n", "m.yaml:3: goals[0].y_m: missing"},
      {"name: x\n", "m.yaml:1: goals: missing"},
      {"name: x\ngoals: []\n", "m.yaml:2: goals: expected a list"},
      {"goals: [{x_m: 1, y_m: 2}]\n", "m.yaml:1: name: missing"},
      {"name: x\ngoals: [{x_m: .nan, y_m: 2}]\n", "m.yaml:2: goals[0].x_m: '.nan' is not finite"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2, tolerance_m: 0}]\n",
       "goals[0].tolerance_m: 0 is outside [0.05, 100]"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\nsegment_length_m: {min: 30, max: 20}\n",
       "m.yaml:3: segment_length_m: max is below min"},
      {"name: x\nserver: localhost\ngoals: [{x_m: 1, y_m: 2}]\n",
       "m.yaml:2: server: 'localhost' is not HOST:PORT"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\nlimits: {max_segments: 2.5}\n",
       "m.yaml:3: limits.max_segments: '2.5' is not a whole number"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\ncost_parameters: {slope_weight: high}\n",
       "m.yaml:3: cost_parameters.slope_weight: 'high' is not a number"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\nlocalise: true\n", "m.yaml:3: localise: unknown key"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}\n", "m.yaml:"},  // a YAML syntax error
      {"", "m.yaml: empty mission file"},
      {"- just\n- a list\n", "m.yaml:1: : expected a mapping"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\napproval: {operator: ''}\n",
       "approval.operator: must not be empty"},
      // A second value for a key would be silently ignored: refused, at its line.
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\ngoals: [{x_m: 90, y_m: 90}]\n",
       "m.yaml:3: goals: given twice"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2, x_m: 3}]\n", "goals[0].x_m: given twice"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\ncost_parameters: {a: 1, a: 2}\n",
       "m.yaml:3: cost_parameters.a: given twice"},
      {"name: x\ngoals: [{x_m: 1, y_m: 2}]\napproval: {operator: \"a\\x1bb\"}\n",
       "approval.operator: control character 0x1b"},
  };
  for (const BadCase& c : cases) {
    auto m = ParseMission(c.text, "m.yaml");
    ASSERT_FALSE(m.ok()) << c.text;
    EXPECT_EQ(m.error().code, ErrorCode::kInvalidArgument) << c.text;
    EXPECT_NE(m.error().message.find(c.expected), std::string::npos)
        << "text:\n"
        << c.text << "message: " << m.error().message << "\nexpected: " << c.expected;
  }
}

TEST(MissionFileTest, FilesOnDisk) {
  const auto dir = test::TempDir("mission_file");
  EXPECT_EQ(LoadMissionFile(dir / "none.yaml").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(LoadMissionFile(dir).error().code, ErrorCode::kInvalidArgument);
  const auto path = dir / "m.yaml";
  std::ofstream(path) << kFull;
  auto m = LoadMissionFile(path);
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  EXPECT_EQ(m->path, path.string());
  EXPECT_EQ(m->goals.size(), 2u);
}

TEST(MissionFileTest, TheDemoMissionIsValid) {
  const auto path = std::filesystem::path(TERRAMESH_SOURCE_DIR) / "docs/missions/demo.yaml";
  auto m = LoadMissionFile(path);
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  ASSERT_EQ(m->goals.size(), 1u);
  EXPECT_EQ(m->approval.policy, ApprovalPolicy::kAuto);
  EXPECT_EQ(m->segment_min_length_m, 20.0);
  EXPECT_EQ(m->segment_max_length_m, 25.0);
}

}  // namespace
}  // namespace terramesh::ground
