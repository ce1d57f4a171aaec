# The console's model and controller: plain C++ over the RoverLink and the archive
# views; no ImGui, no gRPC (ground_app/ui draws it). tm_terrain: the preview mesh's decimation.
tm_add_library(tm_ground_console
  SOURCES console_model.cpp mesh_picker.cpp orbit_camera.cpp shading.cpp
  DEPS tm_ground_link tm_ground_model tm_db tm_terrain tm_core)
