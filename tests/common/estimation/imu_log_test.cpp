#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/estimation/imu_log.hpp"
#include "common/estimation/log_estimator.hpp"
#include "tests/support/test_data.hpp"

namespace terramesh::estimation {
namespace {

constexpr const char* kHeader =
    "t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2";

Result<ImuLog> Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseImuCsv(in, "IMU.csv");
}

TEST(ImuCsv, ReadsRequiredAndOptionalColumnsByName) {
  const std::string text =
      "extra,acc_z_mps2,t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,heading_rad,"
      "ref_qw,ref_qx,ref_qy,ref_qz,movement\n"
      "x,9.8,0.00,0.1,0.2,0.3,0.01,0.02,1.5,1,0,0,0,0\n"
      "y,9.7,0.01,0.1,0.2,0.3,0.01,0.02,nan,nan,nan,nan,nan,1\n";
  Result<ImuLog> log = Parse(text);
  ASSERT_TRUE(log.ok()) << log.error().ToString();
  ASSERT_EQ(log->imu.size(), 2u);
  EXPECT_EQ(log->imu[1].t_s, 0.01);
  EXPECT_EQ(log->imu[0].accel_mps2, Eigen::Vector3d(0.01, 0.02, 9.8));
  EXPECT_EQ(log->imu[0].gyro_radps, Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_TRUE(log->has_heading && log->has_reference && log->has_movement);
  EXPECT_EQ(log->heading_rad[0], 1.5);
  EXPECT_TRUE(std::isnan(log->heading_rad[1]));
  EXPECT_TRUE(std::isnan(log->reference[1].w()));
  EXPECT_EQ(log->movement, (std::vector<bool>{false, true}));
}

TEST(ImuCsv, MissingColumnNamesItAndTheHeaderLine) {
  Result<ImuLog> log =
      Parse("\nt_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2\n0,0,0,0,0,0\n");
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(log.error().message, "IMU.csv: line 2: missing column 'acc_z_mps2'");
  // Only part of the reference.
  log = Parse(std::string(kHeader) + ",ref_qw,ref_qx\n0,0,0,0,0,0,9.8,1,0\n");
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().message.find("missing column 'ref_qy'"), std::string::npos);
}

TEST(ImuCsv, BadNumberNamesTheLineAndColumn) {
  Result<ImuLog> log = Parse(std::string(kHeader) + "\n0,0,0,0,0,0,9.8\n0.01,0,0,abc,0,0,9.8\n");
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error().message, "IMU.csv: line 3: column 'gyr_z_radps': bad number 'abc'");
  log = Parse(std::string(kHeader) + "\n0,0,0,0,0,0,nan\n");
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error().message,
            "IMU.csv: line 2: column 'acc_z_mps2': 'nan' is not a finite number");
  log = Parse(std::string(kHeader) + "\n0,0,0,0,0,0\n");
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().message.find("line 2: expected a value in column 'acc_z_mps2'"),
            std::string::npos)
      << log.error().message;
  log = Parse(std::string(kHeader) + "\n0.1,0,0,0,0,0,9.8\n0.1,0,0,0,0,0,9.8\n");
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().message.find("line 3: t_s 0.1 is not after the previous 0.1"),
            std::string::npos)
      << log.error().message;
  EXPECT_FALSE(Parse("").ok());
  EXPECT_FALSE(Parse(std::string(kHeader) + "\n").ok());
  // Finite but beyond any sensor: refused, not integrated into NaN rows.
  log = Parse(std::string(kHeader) + "\n0,0,0,0,1e308,0,9.8\n");
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error().message,
            "IMU.csv: line 2: column 'acc_x_mps2': 1e308 is beyond +-10000 (no sensor reads that)");
  log = Parse(std::string(kHeader) + "\n0,5000,0,0,0,0,9.8\n");
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().message.find("column 'gyr_x_radps': 5000 is beyond +-1000"),
            std::string::npos)
      << log.error().message;
}

TEST(EstimateCsv, ANonFiniteEstimateIsNeverWritten) {
  const auto path = std::filesystem::temp_directory_path() / "tm_nan_estimate.csv";
  std::filesystem::remove(path);
  std::vector<EstimateRow> rows(2);
  rows[1].t_s = 0.5;
  rows[1].p_map = Eigen::Vector3d(0, std::nan(""), 0);
  rows[0].p_map = Eigen::Vector3d::Zero();
  const Status s = WriteEstimateCsv(path, rows);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kDataLoss);
  EXPECT_NE(s.error().message.find("not finite at t_s 0.5"), std::string::npos)
      << s.error().message;
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(WheelCsv, ParsesAndReportsErrors) {
  std::istringstream good("t_s,v_mps,omega_radps\n0,0.1,0\n0.5,0.2,0.1\n");
  Result<std::vector<WheelReading>> w = ParseWheelCsv(good, "W.csv");
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w->size(), 2u);
  EXPECT_EQ((*w)[1].omega_radps, 0.1);
  std::istringstream bad("t_s,v_mps\n0,0.1\n");
  w = ParseWheelCsv(bad, "W.csv");
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().message, "W.csv: line 1: missing column 'omega_radps'");
}

TEST(EstimateFromLog, StraightDriveWithWheelsAndTheOutputRoundTrips) {
  // 10 s level and still, then a 2 s ramp to 0.5 m/s (the accelerometer sees 0.25 m/s²) and
  // 18 s at that speed, heading 0.3 rad (from the compass column): 9.5 m.
  std::ostringstream imu, wheels;
  imu << kHeader << ",heading_rad\n";
  wheels << "t_s,v_mps,omega_radps\n";
  for (int i = 0; i <= 3000; ++i) {
    const double t = 0.01 * i;
    const bool ramp = i > 1000 && i <= 1200;
    const double v = i <= 1000 ? 0.0 : 0.5 * std::min(1.0, (t - 10.0) / 2.0);
    imu << t << ",0,0,0," << (ramp ? 0.25 : 0.0) << ",0,9.80665," << (i % 10 == 0 ? "0.3" : "nan")
        << "\n";
    if (i % 2 == 0) wheels << t << "," << v << ",0\n";
  }
  std::istringstream imu_in(imu.str()), wheels_in(wheels.str());
  Result<ImuLog> log = ParseImuCsv(imu_in, "IMU.csv");
  Result<std::vector<WheelReading>> w = ParseWheelCsv(wheels_in, "W.csv");
  ASSERT_TRUE(log.ok() && w.ok());
  Result<LogEstimate> est = EstimateFromLog(*log, *w, LogEstimateOptions{});
  ASSERT_TRUE(est.ok()) << est.error().ToString();
  ASSERT_EQ(est->rows.size(), 3001u);
  const Eigen::Vector3d p = *est->rows.back().p_map;
  EXPECT_NEAR(p.x(), 9.5 * std::cos(0.3), 0.02);
  EXPECT_NEAR(p.y(), 9.5 * std::sin(0.3), 0.02);
  EXPECT_NEAR(p.z(), 0.0, 2e-3);
  EXPECT_GT(est->stats.compass_applied, 90);          // while still (10 s at 10 Hz, minus settle)
  EXPECT_GT(est->stats.compass_ignored_moving, 190);  // none while driving
  EXPECT_FALSE(est->rmse.has_value());

  const auto dir = test::TempDir("estimate_csv");
  ASSERT_TRUE(WriteEstimateCsv(dir / "est.csv", est->rows).ok());
  std::ifstream in(dir / "est.csv");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "t_s,qw,qx,qy,qz,x_m,y_m,z_m");
  EXPECT_EQ(first.substr(0, 9), "0.000000,");
  int lines = 2;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, 3002);
}

}  // namespace
}  // namespace terramesh::estimation
