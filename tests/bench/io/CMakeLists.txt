# Scan file IO throughput (docs/io.md, "Benchmarks"); built with TERRAMESH_BUILD_BENCH=ON.
tm_add_benchmark(io_bench SOURCES io_bench.cpp DEPS tm_io)
# Bag import against Python's rosbag module on the same bag (docs/bench/io.md).
tm_add_benchmark(bag_import_bench SOURCES bag_import_bench.cpp DEPS tm_bag_import)
if(TARGET bag_import_bench)
  target_compile_definitions(bag_import_bench PRIVATE
    TERRAMESH_DEFAULT_DATA_DIR="${TERRAMESH_DATA_DIR}"
    TERRAMESH_ROSBAG_READ_PY="${CMAKE_CURRENT_SOURCE_DIR}/rosbag_read.py")
endif()
