# The rover server's speed against in-process baselines in the same run
# (docs/bench/rover_server.md).
tm_add_benchmark(rover_server_bench SOURCES rover_server_bench.cpp
  DEPS tm_rover_server tm_rover_core tm_planning tm_ground_model)
