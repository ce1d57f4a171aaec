// The robot-log commands end to end on real files (docs/operator-guide.md, "Robot logs"):
// `import bag` on the Jackal bag into a real SQLite archive, `archive export log`, `estimate
// --robot` from the archive, the bag and the CSVs (the same track), `evaluate` on analytic tracks,
// `robot check`, and bad input as exit code 2 naming what was wrong.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/integration/child_process.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh {
namespace {

using nlohmann::json;

std::string GroundApp() { return (test::BinDir() / "ground_app").string(); }
const std::filesystem::path kSource = TERRAMESH_SOURCE_DIR;

json LastJson(const std::string& out) {
  std::istringstream in(out);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return json::parse(last);
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RobotCli, ImportEstimateExportAndEstimateAgainOnTheJackalBag) {
  TM_REQUIRE_DATA("odometry/jackal_rl_test2/test2.bag");
  const auto dir = test::TempDir("robot_cli_jackal");
  const std::string bag = (test::DataDir() / "odometry/jackal_rl_test2/test2.bag").string();
  const std::string robot = (kSource / "docs/robots/jackal.yaml").string();
  const std::string archive = (dir / "a.db").string();
  auto imp = test::Run(
      {GroundApp(), "import", "bag", bag, "--robot", robot, "--archive", archive, "--json"});
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  const json j = LastJson(imp.out);
  EXPECT_EQ(j["messages"], 6121);
  EXPECT_EQ(j["imported"], 6121);
  EXPECT_EQ(j["non_monotone_stamps"], 0);
  EXPECT_EQ(j["format"], "ros1");
  EXPECT_EQ(j["streams"]["imu"], 3061);
  EXPECT_EQ(j["streams"]["wheel_odometry"], 3060);
  EXPECT_EQ(j["covariances"]["imu"]["angular_velocity_diag"][0], 2.5e-5);
  const int64_t id = j["mission_id"];

  auto ls = test::Run({GroundApp(), "archive", "ls", "--archive", archive, "--json"});
  ASSERT_EQ(ls.exit_code, 0) << ls.err;
  EXPECT_EQ(LastJson(ls.out)["missions"][0]["kind"], "imported");

  const std::string from_archive = (dir / "archive.csv").string();
  auto est = test::Run({GroundApp(), "estimate", "--robot", robot, "--archive", archive,
                        "--mission", std::to_string(id), "--out", from_archive, "--picture",
                        (dir / "track.png").string(), "--json"});
  ASSERT_EQ(est.exit_code, 0) << est.err;
  const json e = LastJson(est.out);
  EXPECT_EQ(e["samples"], 3061);
  EXPECT_EQ(e["gating"]["gravity"]["suspended"], 0);
  EXPECT_GT(e["gating"]["gravity"]["applied_fraction"].get<double>(), 0.9);
  EXPECT_GT(e["gating"]["disturbance"]["windows_detected_only"].get<int>(), 0);
  EXPECT_EQ(e["initial"]["attitude_source"], "first sample (the log starts moving)");
  EXPECT_TRUE(std::filesystem::file_size(dir / "track.png") > 10000);
  // Near the peer EKF's end (1.02, 3.43), far from the wheel odometry's (-9.13, 21.71): both
  // take their yaw rate from the gyro; the wheels over-read this skid-steer robot's turns.
  const double x = e["final_position_m"]["estimate"][0], y = e["final_position_m"]["estimate"][1];
  EXPECT_LT(std::hypot(x - 1.0206, y - 3.4292), 0.5);
  EXPECT_GT(std::hypot(x + 9.13, y - 21.71), 15.0);

  const auto csv_dir = dir / "csv";
  auto exp = test::Run({GroundApp(), "archive", "export", "log", std::to_string(id), "--archive",
                        archive, "--out", csv_dir.string()});
  ASSERT_EQ(exp.exit_code, 0) << exp.err;
  for (const char* f : {"IMU.csv", "WHEELS.csv", "ODOM.csv", "ROBOT.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(csv_dir / f)) << f;
  }
  const std::string from_csv = (dir / "csv.csv").string();
  auto est2 =
      test::Run({GroundApp(), "estimate", "--robot", robot, "--imu", (csv_dir / "IMU.csv").string(),
                 "--wheels", (csv_dir / "WHEELS.csv").string(), "--out", from_csv});
  ASSERT_EQ(est2.exit_code, 0) << est2.err;
  const std::string from_bag = (dir / "bag.csv").string();
  auto est3 =
      test::Run({GroundApp(), "estimate", "--robot", robot, "--bag", bag, "--out", from_bag});
  ASSERT_EQ(est3.exit_code, 0) << est3.err;
  EXPECT_EQ(Slurp(from_archive), Slurp(from_csv));
  EXPECT_EQ(Slurp(from_archive), Slurp(from_bag));

  auto ev = test::Run({GroundApp(), "evaluate", "--estimate", from_csv, "--reference",
                       (csv_dir / "ODOM.csv").string(), "--json"});
  ASSERT_EQ(ev.exit_code, 0) << ev.err;
  EXPECT_EQ(LastJson(ev.out)["matched"], 3060);
}

TEST(RobotCli, EvaluateAnAnalyticTrack) {
  // The reference: a 100 m straight line at 1 m/s; the estimate: 2 % long and rotated 30 deg.
  const auto dir = test::TempDir("robot_cli_eval");
  {
    std::ofstream ref(dir / "ref.csv"), est(dir / "est.csv");
    ref << "t_s,x_m,y_m,z_m\n";
    est << "t_s,x_m,y_m,z_m\n";
    const double c = std::cos(0.5236), s = std::sin(0.5236);
    for (int i = 0; i <= 1000; ++i) {
      const double x = 0.1 * i, xe = 1.02 * x;
      ref << 0.1 * i << "," << x << ",0,0\n";
      est.precision(17);
      est << 0.1 * i << "," << c * xe << "," << s * xe << ",0\n";
    }
  }
  auto ev =
      test::Run({GroundApp(), "evaluate", "--estimate", (dir / "est.csv").string(), "--reference",
                 (dir / "ref.csv").string(), "--picture", (dir / "both.png").string(), "--json"});
  ASSERT_EQ(ev.exit_code, 0) << ev.err;
  const json j = LastJson(ev.out);
  EXPECT_NEAR(j["distance_m"].get<double>(), 100.0, 1e-9);
  EXPECT_NEAR(j["ate_2d"]["alignment_yaw_deg"].get<double>(), -30.0, 1e-3);
  // ATE = ε σ_x with σ_x of 1001 evenly spaced points over 100 m.
  double sx2 = 0.0;
  for (int i = 0; i <= 1000; ++i) sx2 += std::pow(0.1 * i - 50.0, 2);
  EXPECT_NEAR(j["ate_2d"]["rmse_m"].get<double>(), 0.02 * std::sqrt(sx2 / 1001), 1e-6);
  EXPECT_NEAR(j["rpe"][0]["rmse_m"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(j["final_error_m"].get<double>(), 1.0, 1e-6);
  EXPECT_TRUE(std::filesystem::exists(dir / "both.png"));
}

TEST(RobotCli, BadInputIsExitCodeTwoNamingIt) {
  const auto dir = test::TempDir("robot_cli_bad");
  std::ofstream(dir / "robot.yaml") << "imu: {gyro: {noise_densty: 1}}\n";
  auto r = test::Run({GroundApp(), "robot", "check", (dir / "robot.yaml").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("imu.gyro.noise_densty: unknown key"), std::string::npos) << r.err;
  std::ofstream(dir / "x.bag") << "not a bag\n";
  auto b = test::Run({GroundApp(), "import", "bag", (dir / "x.bag").string(), "--archive",
                      (dir / "a.db").string()});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("not a ROS bag"), std::string::npos) << b.err;
  auto t = test::Run({GroundApp(), "import", "bag", (dir / "x.bag").string(), "--archive",
                      (dir / "a.db").string(), "--topic", "camera=/c"});
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.err.find("unknown role 'camera'"), std::string::npos) << t.err;
  auto e = test::Run({GroundApp(), "evaluate", "--estimate", (dir / "none.csv").string(),
                      "--reference", (dir / "none.csv").string()});
  EXPECT_EQ(e.exit_code, 2);
  auto ok = test::Run({GroundApp(), "robot", "check", (kSource / "docs/robots/sim.yaml").string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("noise_density: 0.00065449846949787352"), std::string::npos);
}

}  // namespace
}  // namespace terramesh
