// Bag import throughput (docs/bench/io.md): the ROS 1 reader (rosbag's storage library + our
// decoding into a RobotLog) on the Jackal bag, against Python's rosbag module reading and
// deserialising the same bag in the same run (a subprocess; its own in-process timing, the
// interpreter's start-up excluded). Bytes are the bag file's size.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "ground_app/importer/bag_reader.hpp"

namespace {

std::filesystem::path JackalBag() {
  const char* env = std::getenv("TERRAMESH_DATA");
  const std::filesystem::path dir = env != nullptr ? env : TERRAMESH_DEFAULT_DATA_DIR;
  return dir / "odometry/jackal_rl_test2/test2.bag";
}

void BM_ImportRos1Jackal(benchmark::State& state) {
  const auto bag = JackalBag();
  if (!std::filesystem::exists(bag)) {
    state.SkipWithError("the Jackal bag is absent (TERRAMESH_DATA)");
    return;
  }
  const auto bytes = static_cast<int64_t>(std::filesystem::file_size(bag));
  int64_t messages = 0;
  for (auto _ : state) {
    auto log = terramesh::importer::ReadRos1Bag(bag);
    if (!log.ok()) {
      state.SkipWithError(log.error().message.c_str());
      return;
    }
    messages = static_cast<int64_t>(log->imu.size() + log->wheel_odometry.size());
    benchmark::DoNotOptimize(log->imu.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["messages"] = static_cast<double>(messages);
  state.counters["msg_per_s"] = benchmark::Counter(static_cast<double>(messages),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ImportRos1Jackal)->Unit(benchmark::kMillisecond);

// Python's rosbag module on the same bag: one pass per iteration, timed inside Python.
void BM_PythonRosbagJackal(benchmark::State& state) {
  const auto bag = JackalBag();
  if (!std::filesystem::exists(bag) || !std::filesystem::exists("/usr/bin/python3")) {
    state.SkipWithError("the Jackal bag or /usr/bin/python3 is absent");
    return;
  }
  const auto bytes = static_cast<int64_t>(std::filesystem::file_size(bag));
  const std::string cmd =
      std::string("/usr/bin/python3 ") + TERRAMESH_ROSBAG_READ_PY + " '" + bag.string() + "' 1";
  for (auto _ : state) {
    std::FILE* p = popen(cmd.c_str(), "r");
    if (p == nullptr) {
      state.SkipWithError("cannot run python3");
      return;
    }
    double seconds = 0.0;
    long n = 0;
    const int got = std::fscanf(p, "%lf %ld", &seconds, &n);
    const int rc = pclose(p);
    if (got != 2 || rc != 0) {
      state.SkipWithError("rosbag_read.py failed (python3-rosbag installed?)");
      return;
    }
    state.SetIterationTime(seconds);
    state.counters["messages"] = static_cast<double>(n);
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_PythonRosbagJackal)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
