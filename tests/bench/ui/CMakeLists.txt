# The console's frame time: a measured --frames run of the real window (under xvfb-run)
# over a synthetic rover link serving a 200k-triangle map and 50 Hz telemetry, against the same
# window with no map and no telemetry. docs/bench/ui.md.
if(NOT TERRAMESH_BUILD_GUI)
  return()
endif()
tm_add_benchmark(ui_frame_bench
  SOURCES ui_frame_bench.cpp
  DEPS tm_ground_ui tm_ground_console tm_core)
