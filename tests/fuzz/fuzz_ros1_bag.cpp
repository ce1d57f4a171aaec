// libFuzzer target: the ROS 1 bag reader (ground_app/importer, rosbag's storage library) on an
// arbitrary file. Never crashes; an error names the file; a log it returns has one decoded message
// per imported count.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "ground_app/importer/bag_reader.hpp"
#include "tests/fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/terramesh-fuzz-ros1-" + std::to_string(getpid()) + ".bag";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  const auto log = terramesh::importer::ReadRos1Bag(path);
  if (log.ok()) {
    int64_t imported = 0;
    for (const auto& t : log->topics) {
      FUZZ_CHECK(t.imported <= t.messages);
      imported += t.imported;
    }
    FUZZ_CHECK(static_cast<size_t>(imported) <= log->imu.size() + log->wheel_odometry.size() +
                                                    log->gps.size() + log->magnetometer.size() +
                                                    log->twist.size() + log->transforms.size() +
                                                    log->clouds.size());
  } else {
    FUZZ_CHECK(log.error().message.rfind(path, 0) == 0);
  }
  return 0;
}
