#include "common/estimation/imu_log.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <istream>
#include <map>
#include <sstream>

namespace terramesh::estimation {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> SplitCsv(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(Trim(line.substr(start)));
      break;
    }
    out.push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
  return out;
}

// A CSV with a header, read row by row, with errors that name the file, line and column.
class CsvReader {
 public:
  CsvReader(std::istream& in, std::string_view source) : in_(in), source_(source) {}

  Status ReadHeader() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      if (Trim(line).empty()) continue;
      header_ = line;
      header_line_no_ = line_no_;
      const auto names = SplitCsv(header_);
      for (size_t i = 0; i < names.size(); ++i) columns_[std::string(names[i])] = i;
      return Status::Ok();
    }
    return InvalidArgument(std::string(source_) + ": empty file (expected a header row)");
  }

  bool Has(const std::string& name) const { return columns_.count(name) > 0; }

  Result<size_t> Require(const std::string& name) const {
    auto it = columns_.find(name);
    if (it == columns_.end()) {
      return InvalidArgument(std::string(source_) + ": line " + std::to_string(header_line()) +
                             ": missing column '" + name + "'");
    }
    return it->second;
  }

  // False at the end of the file.
  bool Next() {
    while (std::getline(in_, row_)) {
      ++line_no_;
      if (Trim(row_).empty()) continue;
      fields_ = SplitCsv(row_);
      return true;
    }
    return false;
  }

  // allow_nan: "nan" is accepted (optional values); otherwise it must be finite. |value| at most
  // max_abs: a value no sensor produces (1e308 m/s^2) is bad input, not data to integrate.
  Result<double> Number(size_t column, const std::string& name, bool allow_nan,
                        double max_abs) const {
    if (column >= fields_.size()) {
      return InvalidArgument(Where() + ": expected a value in column '" + name + "' (field " +
                             std::to_string(column + 1) + "), the row has " +
                             std::to_string(fields_.size()) + " fields");
    }
    const std::string_view f = fields_[column];
    double v = 0.0;
    const char* first = f.data();
    const char* last = f.data() + f.size();
    if (!f.empty() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (f.empty() || ec != std::errc() || ptr != last) {
      return InvalidArgument(Where() + ": column '" + name + "': bad number '" + std::string(f) +
                             "'");
    }
    if (std::isnan(v) && allow_nan) return v;
    if (!std::isfinite(v)) {
      return InvalidArgument(Where() + ": column '" + name + "': '" + std::string(f) +
                             "' is not a finite number");
    }
    if (std::abs(v) > max_abs) {
      std::ostringstream s;
      s << Where() << ": column '" << name << "': " << std::string(f) << " is beyond +-" << max_abs
        << " (no sensor reads that)";
      return InvalidArgument(s.str());
    }
    return v;
  }

  std::string Where() const { return std::string(source_) + ": line " + std::to_string(line_no_); }
  int header_line() const { return header_line_no_; }

 private:
  std::istream& in_;
  std::string_view source_;
  std::string header_;
  std::string row_;
  std::vector<std::string_view> fields_;
  std::map<std::string, size_t> columns_;
  int line_no_ = 0;
  int header_line_no_ = 0;
};

// Beyond any sensor's reading: 1000 g, 1000 rad/s, 1000 m/s; times up to ~3000 years.
constexpr double kMaxAccelMps2 = 1e4;
constexpr double kMaxRateRadps = 1e3;
constexpr double kMaxSpeedMps = 1e3;
constexpr double kMaxAngleRad = 1e3;
constexpr double kMaxTimeS = 1e11;
constexpr double kMaxPositionM = 1e8;  // a track anywhere on a planet, in metres

Status CheckTime(const CsvReader& csv, double t, std::optional<double>& previous) {
  if (previous && !(t > *previous)) {
    std::ostringstream s;
    s << csv.Where() << ": t_s " << t << " is not after the previous " << *previous;
    return InvalidArgument(s.str());
  }
  previous = t;
  return Status::Ok();
}

}  // namespace

Result<ImuLog> ParseImuCsv(std::istream& in, std::string_view source) {
  CsvReader csv(in, source);
  TM_RETURN_IF_ERROR(csv.ReadHeader());
  static const char* kRequired[] = {"t_s",        "gyr_x_radps", "gyr_y_radps", "gyr_z_radps",
                                    "acc_x_mps2", "acc_y_mps2",  "acc_z_mps2"};
  size_t col[7];
  for (int i = 0; i < 7; ++i) {
    Result<size_t> c = csv.Require(kRequired[i]);
    if (!c.ok()) return c.error();
    col[i] = *c;
  }
  ImuLog log;
  size_t heading_col = 0;
  if (csv.Has("heading_rad")) {
    log.has_heading = true;
    heading_col = *csv.Require("heading_rad");
  }
  static const char* kRef[] = {"ref_qw", "ref_qx", "ref_qy", "ref_qz"};
  size_t ref_col[4] = {0, 0, 0, 0};
  if (csv.Has("ref_qw") || csv.Has("ref_qx") || csv.Has("ref_qy") || csv.Has("ref_qz")) {
    log.has_reference = true;
    for (int i = 0; i < 4; ++i) {
      Result<size_t> c = csv.Require(kRef[i]);
      if (!c.ok()) return c.error();
      ref_col[i] = *c;
    }
  }
  static const char* kOri[] = {"ori_qw", "ori_qx", "ori_qy", "ori_qz"};
  size_t ori_col[4] = {0, 0, 0, 0};
  if (csv.Has("ori_qw") || csv.Has("ori_qx") || csv.Has("ori_qy") || csv.Has("ori_qz")) {
    log.has_orientation = true;
    for (int i = 0; i < 4; ++i) {
      Result<size_t> c = csv.Require(kOri[i]);
      if (!c.ok()) return c.error();
      ori_col[i] = *c;
    }
  }
  size_t movement_col = 0;
  if (csv.Has("movement")) {
    log.has_movement = true;
    movement_col = *csv.Require("movement");
  }

  std::optional<double> previous_t;
  while (csv.Next()) {
    double v[7];
    for (int i = 0; i < 7; ++i) {
      Result<double> x = csv.Number(col[i], kRequired[i], false,
                                    i == 0  ? kMaxTimeS
                                    : i < 4 ? kMaxRateRadps
                                            : kMaxAccelMps2);
      if (!x.ok()) return x.error();
      v[i] = *x;
    }
    TM_RETURN_IF_ERROR(CheckTime(csv, v[0], previous_t));
    ImuReading r;
    r.t_s = v[0];
    r.gyro_radps = Eigen::Vector3d(v[1], v[2], v[3]);
    r.accel_mps2 = Eigen::Vector3d(v[4], v[5], v[6]);
    log.imu.push_back(r);
    if (log.has_heading) {
      Result<double> h = csv.Number(heading_col, "heading_rad", true, kMaxAngleRad);
      if (!h.ok()) return h.error();
      log.heading_rad.push_back(*h);
    }
    if (log.has_reference) {
      double q[4];
      for (int i = 0; i < 4; ++i) {
        Result<double> x = csv.Number(ref_col[i], kRef[i], true, 2.0);
        if (!x.ok()) return x.error();
        q[i] = *x;
      }
      log.reference.emplace_back(q[0], q[1], q[2], q[3]);
    }
    if (log.has_orientation) {
      double q[4];
      for (int i = 0; i < 4; ++i) {
        Result<double> x = csv.Number(ori_col[i], kOri[i], true, 2.0);
        if (!x.ok()) return x.error();
        q[i] = *x;
      }
      log.orientation.emplace_back(q[0], q[1], q[2], q[3]);
    }
    if (log.has_movement) {
      Result<double> m = csv.Number(movement_col, "movement", false, 1.0);
      if (!m.ok()) return m.error();
      log.movement.push_back(*m != 0.0);
    }
  }
  if (log.imu.empty()) {
    return InvalidArgument(std::string(source) + ": no data rows after the header");
  }
  return log;
}

Result<ImuLog> ReadImuCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open");
  return ParseImuCsv(in, path.string());
}

Result<std::vector<WheelReading>> ParseWheelCsv(std::istream& in, std::string_view source) {
  CsvReader csv(in, source);
  TM_RETURN_IF_ERROR(csv.ReadHeader());
  static const char* kRequired[] = {"t_s", "v_mps", "omega_radps"};
  size_t col[3];
  for (int i = 0; i < 3; ++i) {
    Result<size_t> c = csv.Require(kRequired[i]);
    if (!c.ok()) return c.error();
    col[i] = *c;
  }
  std::vector<WheelReading> out;
  std::optional<double> previous_t;
  while (csv.Next()) {
    double v[3];
    for (int i = 0; i < 3; ++i) {
      Result<double> x = csv.Number(col[i], kRequired[i], false,
                                    i == 0   ? kMaxTimeS
                                    : i == 1 ? kMaxSpeedMps
                                             : kMaxRateRadps);
      if (!x.ok()) return x.error();
      v[i] = *x;
    }
    TM_RETURN_IF_ERROR(CheckTime(csv, v[0], previous_t));
    out.push_back(WheelReading{v[0], v[1], v[2]});
  }
  if (out.empty()) return InvalidArgument(std::string(source) + ": no data rows after the header");
  return out;
}

Result<std::vector<WheelReading>> ReadWheelCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open");
  return ParseWheelCsv(in, path.string());
}

Status WriteEstimateCsv(const std::filesystem::path& path, const std::vector<EstimateRow>& rows) {
  bool with_position = !rows.empty();
  for (const EstimateRow& r : rows) with_position = with_position && r.p_map.has_value();
  // A non-finite estimate is never written as data: the caller hears where it diverged.
  for (const EstimateRow& r : rows) {
    if (!std::isfinite(r.t_s) || !r.q_map_body.coeffs().allFinite() ||
        (r.p_map && !r.p_map->allFinite())) {
      std::ostringstream s;
      s << path.string() << ": the estimate is not finite at t_s " << r.t_s
        << " (the input drove it out of range); nothing written";
      return DataLoss(s.str());
    }
  }
  std::FILE* f = std::fopen(path.string().c_str(), "w");
  if (f == nullptr) return Unavailable(path.string() + ": cannot open for writing");
  std::fputs(with_position ? "t_s,qw,qx,qy,qz,x_m,y_m,z_m\n" : "t_s,qw,qx,qy,qz\n", f);
  for (const EstimateRow& r : rows) {
    const Eigen::Quaterniond& q = r.q_map_body;
    std::fprintf(f, "%.6f,%.9f,%.9f,%.9f,%.9f", r.t_s, q.w(), q.x(), q.y(), q.z());
    if (with_position) {
      std::fprintf(f, ",%.6f,%.6f,%.6f", r.p_map->x(), r.p_map->y(), r.p_map->z());
    }
    std::fputc('\n', f);
  }
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) return Unavailable(path.string() + ": write failed");
  return Status::Ok();
}

SensorStreams StreamsFromImuLog(const ImuLog& log, const std::vector<WheelReading>& wheels) {
  SensorStreams s;
  s.imu.reserve(log.imu.size());
  for (size_t i = 0; i < log.imu.size(); ++i) {
    ImuInput in;
    in.t_s = log.imu[i].t_s;
    in.gyro_radps = log.imu[i].gyro_radps;
    in.accel_mps2 = log.imu[i].accel_mps2;
    if (log.has_orientation && log.orientation[i].coeffs().allFinite() &&
        log.orientation[i].norm() > 0.5) {
      // Normalised only when it is not already (a written-and-read unit quaternion keeps its bits).
      const Eigen::Quaterniond& q = log.orientation[i];
      in.q_world_imu = std::abs(q.norm() - 1.0) > 1e-12 ? q.normalized() : q;
    }
    s.imu.push_back(in);
    if (log.has_heading && std::isfinite(log.heading_rad[i])) {
      s.compass.push_back(HeadingInput{in.t_s, log.heading_rad[i]});
    }
  }
  s.wheels = wheels;
  return s;
}

namespace {

struct File {
  std::FILE* f = nullptr;
  ~File() {
    if (f != nullptr) std::fclose(f);
  }
  Status Close(const std::filesystem::path& path) {
    const bool failed = std::ferror(f) != 0;
    const int rc = std::fclose(f);
    f = nullptr;
    if (rc != 0 || failed) return Unavailable(path.string() + ": write failed");
    return Status::Ok();
  }
};

}  // namespace

Status WriteImuInputsCsv(const std::filesystem::path& path, const std::vector<ImuInput>& imu) {
  bool with_q = false;
  for (const ImuInput& r : imu) with_q = with_q || r.q_world_imu.has_value();
  File file{std::fopen(path.string().c_str(), "w")};
  if (file.f == nullptr) return Unavailable(path.string() + ": cannot open for writing");
  std::fputs("t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2", file.f);
  std::fputs(with_q ? ",ori_qw,ori_qx,ori_qy,ori_qz\n" : "\n", file.f);
  for (const ImuInput& r : imu) {
    std::fprintf(file.f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", r.t_s, r.gyro_radps.x(),
                 r.gyro_radps.y(), r.gyro_radps.z(), r.accel_mps2.x(), r.accel_mps2.y(),
                 r.accel_mps2.z());
    if (with_q) {
      if (r.q_world_imu) {
        const Eigen::Quaterniond& q = *r.q_world_imu;
        std::fprintf(file.f, ",%.17g,%.17g,%.17g,%.17g", q.w(), q.x(), q.y(), q.z());
      } else {
        std::fputs(",nan,nan,nan,nan", file.f);
      }
    }
    std::fputc('\n', file.f);
  }
  return file.Close(path);
}

Status WriteWheelCsv(const std::filesystem::path& path, const std::vector<WheelReading>& wheels) {
  File file{std::fopen(path.string().c_str(), "w")};
  if (file.f == nullptr) return Unavailable(path.string() + ": cannot open for writing");
  std::fputs("t_s,v_mps,omega_radps\n", file.f);
  for (const WheelReading& w : wheels) {
    std::fprintf(file.f, "%.17g,%.17g,%.17g\n", w.t_s, w.v_mps, w.omega_radps);
  }
  return file.Close(path);
}

Status WriteTrackCsv(const std::filesystem::path& path, const std::vector<TrackPoint>& track) {
  bool with_q = !track.empty();
  for (const TrackPoint& p : track) with_q = with_q && p.q.has_value();
  File file{std::fopen(path.string().c_str(), "w")};
  if (file.f == nullptr) return Unavailable(path.string() + ": cannot open for writing");
  std::fputs(with_q ? "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n" : "t_s,x_m,y_m,z_m\n", file.f);
  for (const TrackPoint& p : track) {
    std::fprintf(file.f, "%.17g,%.17g,%.17g,%.17g", p.t_s, p.p_m.x(), p.p_m.y(), p.p_m.z());
    if (with_q) {
      std::fprintf(file.f, ",%.17g,%.17g,%.17g,%.17g", p.q->w(), p.q->x(), p.q->y(), p.q->z());
    }
    std::fputc('\n', file.f);
  }
  return file.Close(path);
}

Result<std::vector<TrackPoint>> ParseTrackCsv(std::istream& in, std::string_view source) {
  CsvReader csv(in, source);
  TM_RETURN_IF_ERROR(csv.ReadHeader());
  static const char* kRequired[] = {"t_s", "x_m", "y_m", "z_m"};
  size_t col[4];
  for (int i = 0; i < 4; ++i) {
    Result<size_t> c = csv.Require(kRequired[i]);
    if (!c.ok()) return c.error();
    col[i] = *c;
  }
  static const char* kQ[] = {"qw", "qx", "qy", "qz"};
  const bool with_q = csv.Has("qw") || csv.Has("qx") || csv.Has("qy") || csv.Has("qz");
  size_t qcol[4] = {0, 0, 0, 0};
  if (with_q) {
    for (int i = 0; i < 4; ++i) {
      Result<size_t> c = csv.Require(kQ[i]);
      if (!c.ok()) return c.error();
      qcol[i] = *c;
    }
  }
  std::vector<TrackPoint> out;
  std::optional<double> previous_t;
  while (csv.Next()) {
    double v[4];
    for (int i = 0; i < 4; ++i) {
      Result<double> x =
          csv.Number(col[i], kRequired[i], false, i == 0 ? kMaxTimeS : kMaxPositionM);
      if (!x.ok()) return x.error();
      v[i] = *x;
    }
    TM_RETURN_IF_ERROR(CheckTime(csv, v[0], previous_t));
    TrackPoint p;
    p.t_s = v[0];
    p.p_m = Eigen::Vector3d(v[1], v[2], v[3]);
    if (with_q) {
      double q[4];
      for (int i = 0; i < 4; ++i) {
        Result<double> x = csv.Number(qcol[i], kQ[i], true, 2.0);
        if (!x.ok()) return x.error();
        q[i] = *x;
      }
      const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      if (quat.coeffs().allFinite() && quat.norm() > 0.5) p.q = quat.normalized();
    }
    out.push_back(p);
  }
  if (out.empty()) return InvalidArgument(std::string(source) + ": no data rows after the header");
  return out;
}

Result<std::vector<TrackPoint>> ReadTrackCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open");
  return ParseTrackCsv(in, path.string());
}

}  // namespace terramesh::estimation
