// libFuzzer target: the ROS 2 CDR decoders (ground_app/importer/ros2_cdr.hpp) on arbitrary bytes.
// The first byte picks the message type; the rest is the payload. Never crashes, never allocates
// more than the payload can describe; a decoded cloud has finite points and matching intensities.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "ground_app/importer/ros2_cdr.hpp"
#include "tests/fuzz/fuzz_check.hpp"

using namespace terramesh::importer;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::span<const uint8_t> bytes(data + 1, size - 1);
  switch (data[0] % 7) {
    case 0:
      (void)DecodeCdrImu(bytes);
      break;
    case 1:
      (void)DecodeCdrMagneticField(bytes);
      break;
    case 2:
      (void)DecodeCdrNavSatFix(bytes);
      break;
    case 3:
      (void)DecodeCdrOdometry(bytes);
      break;
    case 4:
      (void)DecodeCdrTwistStamped(bytes);
      break;
    case 5: {
      const auto tf = DecodeCdrTfMessage(bytes);
      if (tf.ok()) FUZZ_CHECK(tf->size() * 72 <= bytes.size());
      break;
    }
    default: {
      const auto cloud = DecodeCdrPointCloud2(bytes);
      if (cloud.ok()) {
        FUZZ_CHECK(cloud->intensity.empty() || cloud->intensity.size() == cloud->points_m.size());
        FUZZ_CHECK(cloud->points_m.size() <= bytes.size());
        for (const auto& p : cloud->points_m) FUZZ_CHECK(p.allFinite());
      }
      break;
    }
  }
  return 0;
}
