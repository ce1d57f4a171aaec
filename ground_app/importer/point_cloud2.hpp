// sensor_msgs/PointCloud2's payload decoded into a StampedCloud (common/core/robot_log.hpp), shared
// by the ROS 1 and ROS 2 readers: the x, y, z fields (FLOAT32 or FLOAT64, count 1) and an optional
// intensity field (any numeric type), little-endian; every offset, step and size is checked against
// the payload before a byte is read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"

namespace terramesh::importer {

struct PointField {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype =
      0;  // 1 INT8, 2 UINT8, 3 INT16, 4 UINT16, 5 INT32, 6 UINT32, 7 FLOAT32, 8 FLOAT64
  uint32_t count = 1;
};

struct PointCloud2Layout {
  uint32_t height = 0;
  uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0;
  uint32_t row_step = 0;
};

// Points past max_points are refused (a cloud is at most that big).
inline constexpr int64_t kMaxCloudPoints = 20'000'000;

// Fills cloud.points_m / intensity / height / width / dropped_non_finite from the layout and data.
// C++17 (the ROS 1 reader's translation unit is compiled as C++17: ROS 1's message headers use
// std::allocator<void>::rebind, which C++20 removed).
Status DecodePointCloud2(const PointCloud2Layout& layout, const uint8_t* data, size_t size,
                         StampedCloud& cloud);

}  // namespace terramesh::importer
