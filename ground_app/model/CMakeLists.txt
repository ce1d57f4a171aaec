# The ground's model: plain C++ over the archive (no gRPC, no ImGui): archive views and exports,
# mission files.
tm_add_library(tm_ground_model
  SOURCES archive_view.cpp archive_export.cpp mission_file.cpp rover_reports.cpp certificates.cpp
  DEPS tm_core tm_api tm_db tm_io
  PRIVATE_DEPS yaml-cpp OpenSSL::Crypto)
