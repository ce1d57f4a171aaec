#include "ground_app/importer/point_cloud2.hpp"

#include <cmath>
#include <cstring>

namespace terramesh::importer {
namespace {

int SizeOf(uint8_t datatype) {
  switch (datatype) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
      return 8;
    default:
      return 0;
  }
}

double ReadValue(const uint8_t* p, uint8_t datatype) {
  switch (datatype) {
    case 1: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case 2:
      return *p;
    case 3: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case 4: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case 5: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case 6: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case 7: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
}

}  // namespace

Status DecodePointCloud2(const PointCloud2Layout& layout, const uint8_t* data, size_t size,
                         StampedCloud& cloud) {
  if (layout.is_bigendian) return InvalidArgument("PointCloud2: big-endian clouds are not read");
  const PointField* f[4] = {nullptr, nullptr, nullptr, nullptr};
  const char* names[4] = {"x", "y", "z", "intensity"};
  for (const PointField& field : layout.fields) {
    for (int k = 0; k < 4; ++k) {
      if (field.name == names[k]) f[k] = &field;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (f[k] == nullptr) {
      return InvalidArgument(std::string("PointCloud2: no '") + names[k] + "' field");
    }
    if (f[k]->datatype != 7 && f[k]->datatype != 8) {
      return InvalidArgument(std::string("PointCloud2: field '") + names[k] +
                             "' is not FLOAT32 or FLOAT64 (datatype " +
                             std::to_string(f[k]->datatype) + ")");
    }
  }
  for (int k = 0; k < 4; ++k) {
    if (f[k] == nullptr) continue;
    const int field_size = SizeOf(f[k]->datatype);
    if (field_size == 0) {
      return InvalidArgument(std::string("PointCloud2: field '") + names[k] +
                             "' has an unknown datatype " + std::to_string(f[k]->datatype));
    }
    if (f[k]->count < 1 || static_cast<uint64_t>(f[k]->offset) + static_cast<uint64_t>(field_size) >
                               layout.point_step) {
      return InvalidArgument(std::string("PointCloud2: field '") + names[k] + "' (offset " +
                             std::to_string(f[k]->offset) + ") does not fit the point step " +
                             std::to_string(layout.point_step));
    }
  }
  const uint64_t n = static_cast<uint64_t>(layout.width) * layout.height;
  if (n > static_cast<uint64_t>(kMaxCloudPoints)) {
    return InvalidArgument("PointCloud2: " + std::to_string(n) + " points (at most " +
                           std::to_string(kMaxCloudPoints) + ")");
  }
  if (n > 0 && (static_cast<uint64_t>(layout.point_step) * layout.width > layout.row_step)) {
    return InvalidArgument("PointCloud2: row_step " + std::to_string(layout.row_step) +
                           " is less than width x point_step");
  }
  if (static_cast<uint64_t>(layout.row_step) * layout.height > size) {
    return InvalidArgument("PointCloud2: " + std::to_string(size) +
                           " bytes of data, the layout needs " +
                           std::to_string(static_cast<uint64_t>(layout.row_step) * layout.height));
  }
  cloud.height = layout.height;
  cloud.width = layout.width;
  cloud.points_m.clear();
  cloud.intensity.clear();
  cloud.dropped_non_finite = 0;
  if (n == 0) return Status::Ok();  // (a zero width with a huge height must not loop)
  cloud.points_m.reserve(n);
  if (f[3] != nullptr) cloud.intensity.reserve(n);
  for (uint32_t r = 0; r < layout.height; ++r) {
    const uint8_t* row = data + static_cast<size_t>(r) * layout.row_step;
    for (uint32_t c = 0; c < layout.width; ++c) {
      const uint8_t* p = row + static_cast<size_t>(c) * layout.point_step;
      const Eigen::Vector3d xyz(ReadValue(p + f[0]->offset, f[0]->datatype),
                                ReadValue(p + f[1]->offset, f[1]->datatype),
                                ReadValue(p + f[2]->offset, f[2]->datatype));
      if (!xyz.allFinite()) {
        ++cloud.dropped_non_finite;
        continue;
      }
      cloud.points_m.push_back(xyz);
      if (f[3] != nullptr) {
        cloud.intensity.push_back(static_cast<float>(ReadValue(p + f[3]->offset, f[3]->datatype)));
      }
    }
  }
  return Status::Ok();
}

}  // namespace terramesh::importer
