#include "ground_app/importer/ros2_cdr.hpp"

#include <bit>
#include <cstring>

namespace terramesh::importer {
namespace {

class CdrReader {
 public:
  explicit CdrReader(std::span<const uint8_t> bytes) : bytes_(bytes) {}

  Status Header() {
    if (bytes_.size() < 4) return InvalidArgument("CDR: fewer than 4 bytes (no encapsulation)");
    if (bytes_[0] != 0 || (bytes_[1] != 0 && bytes_[1] != 1)) {
      return InvalidArgument("CDR: encapsulation " + std::to_string(bytes_[0]) + " " +
                             std::to_string(bytes_[1]) + " is not plain CDR (0 0 or 0 1)");
    }
    little_ = bytes_[1] == 1;
    pos_ = 4;
    return Status::Ok();
  }

  template <class T>
  Status Read(const char* field, T& out) {
    constexpr size_t n = sizeof(T);
    const size_t aligned = 4 + ((pos_ - 4 + n - 1) / n) * n;
    if (aligned > bytes_.size() || bytes_.size() - aligned < n) return Short(field);
    uint8_t raw[n];
    std::memcpy(raw, bytes_.data() + aligned, n);
    if (little_ != (std::endian::native == std::endian::little)) {
      for (size_t i = 0; i < n / 2; ++i) std::swap(raw[i], raw[n - 1 - i]);
    }
    std::memcpy(&out, raw, n);
    pos_ = aligned + n;
    return Status::Ok();
  }

  Status String(const char* field, std::string& out) {
    uint32_t len = 0;
    TM_RETURN_IF_ERROR(Read(field, len));
    if (len > bytes_.size() - pos_) return Short(field);
    if (len == 0) {
      out.clear();
      return Status::Ok();
    }
    const char* p = reinterpret_cast<const char*>(bytes_.data() + pos_);
    out.assign(p, p[len - 1] == '\0' ? len - 1 : len);
    pos_ += len;
    return Status::Ok();
  }

  // A sequence count, refused when even elements of min_element_bytes could not fit.
  Status Count(const char* field, size_t min_element_bytes, uint32_t& out) {
    TM_RETURN_IF_ERROR(Read(field, out));
    if (min_element_bytes > 0 &&
        static_cast<uint64_t>(out) * min_element_bytes > bytes_.size() - pos_) {
      return InvalidArgument(std::string("CDR: ") + field + ": " + std::to_string(out) +
                             " elements cannot fit the " + std::to_string(bytes_.size() - pos_) +
                             " bytes left");
    }
    return Status::Ok();
  }

  Status Bytes(const char* field, uint32_t n, std::span<const uint8_t>& out) {
    if (n > bytes_.size() - pos_) return Short(field);
    out = bytes_.subspan(pos_, n);
    pos_ += n;
    return Status::Ok();
  }

  Status Vector3(const char* field, Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) TM_RETURN_IF_ERROR(Read(field, v[k]));
    return Status::Ok();
  }
  Status Quaternion(const char* field, Eigen::Quaterniond& q) {
    double x = 0, y = 0, z = 0, w = 0;
    TM_RETURN_IF_ERROR(Read(field, x));
    TM_RETURN_IF_ERROR(Read(field, y));
    TM_RETURN_IF_ERROR(Read(field, z));
    TM_RETURN_IF_ERROR(Read(field, w));
    q = Eigen::Quaterniond(w, x, y, z);
    return Status::Ok();
  }
  template <size_t N>
  Status Array(const char* field, std::array<double, N>& a) {
    for (double& v : a) TM_RETURN_IF_ERROR(Read(field, v));
    return Status::Ok();
  }
  Status StdHeader(MessageStamp& h) {
    int32_t sec = 0;
    uint32_t nanosec = 0;
    TM_RETURN_IF_ERROR(Read("header.stamp.sec", sec));
    TM_RETURN_IF_ERROR(Read("header.stamp.nanosec", nanosec));
    if (nanosec >= 1'000'000'000u) {
      return InvalidArgument("CDR: header.stamp.nanosec " + std::to_string(nanosec) +
                             " is not below 1e9");
    }
    h.stamp_ns = static_cast<int64_t>(sec) * 1'000'000'000 + nanosec;
    return String("header.frame_id", h.frame_id);
  }

 private:
  Status Short(const char* field) const {
    return InvalidArgument(std::string("CDR: the message ends inside '") + field + "' (" +
                           std::to_string(bytes_.size()) + " bytes)");
  }
  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  bool little_ = true;
};

}  // namespace

Result<ImuMessage> DecodeCdrImu(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  ImuMessage m;
  TM_RETURN_IF_ERROR(r.Header());
  TM_RETURN_IF_ERROR(r.StdHeader(m.header));
  TM_RETURN_IF_ERROR(r.Quaternion("orientation", m.orientation));
  TM_RETURN_IF_ERROR(r.Array("orientation_covariance", m.orientation_covariance));
  TM_RETURN_IF_ERROR(r.Vector3("angular_velocity", m.angular_velocity_radps));
  TM_RETURN_IF_ERROR(r.Array("angular_velocity_covariance", m.angular_velocity_covariance));
  TM_RETURN_IF_ERROR(r.Vector3("linear_acceleration", m.linear_acceleration_mps2));
  TM_RETURN_IF_ERROR(r.Array("linear_acceleration_covariance", m.linear_acceleration_covariance));
  return m;
}

Result<MagneticFieldMessage> DecodeCdrMagneticField(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  MagneticFieldMessage m;
  TM_RETURN_IF_ERROR(r.Header());
  TM_RETURN_IF_ERROR(r.StdHeader(m.header));
  TM_RETURN_IF_ERROR(r.Vector3("magnetic_field", m.field_t));
  TM_RETURN_IF_ERROR(r.Array("magnetic_field_covariance", m.field_covariance));
  return m;
}

Result<NavSatFixMessage> DecodeCdrNavSatFix(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  NavSatFixMessage m;
  TM_RETURN_IF_ERROR(r.Header());
  TM_RETURN_IF_ERROR(r.StdHeader(m.header));
  int8_t status = 0;
  uint16_t service = 0;
  TM_RETURN_IF_ERROR(r.Read("status.status", status));
  TM_RETURN_IF_ERROR(r.Read("status.service", service));
  m.status = status;
  m.service = service;
  TM_RETURN_IF_ERROR(r.Read("latitude", m.latitude_deg));
  TM_RETURN_IF_ERROR(r.Read("longitude", m.longitude_deg));
  TM_RETURN_IF_ERROR(r.Read("altitude", m.altitude_m));
  TM_RETURN_IF_ERROR(r.Array("position_covariance", m.position_covariance));
  uint8_t type = 0;
  TM_RETURN_IF_ERROR(r.Read("position_covariance_type", type));
  m.covariance_type = type;
  return m;
}

Result<OdometryMessage> DecodeCdrOdometry(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  OdometryMessage m;
  TM_RETURN_IF_ERROR(r.Header());
  TM_RETURN_IF_ERROR(r.StdHeader(m.header));
  TM_RETURN_IF_ERROR(r.String("child_frame_id", m.child_frame_id));
  TM_RETURN_IF_ERROR(r.Vector3("pose.pose.position", m.position_m));
  TM_RETURN_IF_ERROR(r.Quaternion("pose.pose.orientation", m.orientation));
  TM_RETURN_IF_ERROR(r.Array("pose.covariance", m.pose_covariance));
  TM_RETURN_IF_ERROR(r.Vector3("twist.twist.linear", m.linear_mps));
  TM_RETURN_IF_ERROR(r.Vector3("twist.twist.angular", m.angular_radps));
  TM_RETURN_IF_ERROR(r.Array("twist.covariance", m.twist_covariance));
  return m;
}

Result<TwistMessage> DecodeCdrTwistStamped(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  TwistMessage m;
  TM_RETURN_IF_ERROR(r.Header());
  TM_RETURN_IF_ERROR(r.StdHeader(m.header));
  TM_RETURN_IF_ERROR(r.Vector3("twist.linear", m.linear_mps));
  TM_RETURN_IF_ERROR(r.Vector3("twist.angular", m.angular_radps));
  return m;
}

Result<std::vector<TransformMessage>> DecodeCdrTfMessage(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  TM_RETURN_IF_ERROR(r.Header());
  uint32_t n = 0;
  // A TransformStamped is at least 8 (stamp) + 4 + 4 (two empty strings) + 56 (7 doubles) bytes.
  TM_RETURN_IF_ERROR(r.Count("transforms", 72, n));
  std::vector<TransformMessage> out(n);
  for (TransformMessage& t : out) {
    TM_RETURN_IF_ERROR(r.StdHeader(t.header));
    TM_RETURN_IF_ERROR(r.String("child_frame_id", t.child_frame_id));
    TM_RETURN_IF_ERROR(r.Vector3("transform.translation", t.translation_m));
    TM_RETURN_IF_ERROR(r.Quaternion("transform.rotation", t.rotation));
  }
  return out;
}

Result<StampedCloud> DecodeCdrPointCloud2(std::span<const uint8_t> bytes) {
  CdrReader r(bytes);
  StampedCloud c;
  PointCloud2Layout layout;
  TM_RETURN_IF_ERROR(r.Header());
  TM_RETURN_IF_ERROR(r.StdHeader(c.header));
  TM_RETURN_IF_ERROR(r.Read("height", layout.height));
  TM_RETURN_IF_ERROR(r.Read("width", layout.width));
  uint32_t nf = 0;
  TM_RETURN_IF_ERROR(r.Count("fields", 13, nf));  // string (4) + offset (4) + type (1) + count (4)
  layout.fields.resize(nf);
  for (PointField& f : layout.fields) {
    TM_RETURN_IF_ERROR(r.String("fields.name", f.name));
    TM_RETURN_IF_ERROR(r.Read("fields.offset", f.offset));
    TM_RETURN_IF_ERROR(r.Read("fields.datatype", f.datatype));
    TM_RETURN_IF_ERROR(r.Read("fields.count", f.count));
  }
  uint8_t big = 0;
  TM_RETURN_IF_ERROR(r.Read("is_bigendian", big));
  layout.is_bigendian = big != 0;
  TM_RETURN_IF_ERROR(r.Read("point_step", layout.point_step));
  TM_RETURN_IF_ERROR(r.Read("row_step", layout.row_step));
  uint32_t nd = 0;
  TM_RETURN_IF_ERROR(r.Count("data", 1, nd));
  std::span<const uint8_t> data;
  TM_RETURN_IF_ERROR(r.Bytes("data", nd, data));
  TM_RETURN_IF_ERROR(DecodePointCloud2(layout, data.data(), data.size(), c));
  return c;
}

}  // namespace terramesh::importer
