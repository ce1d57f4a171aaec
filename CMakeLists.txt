cmake_minimum_required(VERSION 3.25)
project(terramesh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(TERRAMESH_WERROR "Treat warnings as errors (CI sets this)" OFF)
option(TERRAMESH_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(TERRAMESH_BUILD_TESTS "Build the tests" ON)
option(TERRAMESH_BUILD_BENCH "Build the Google Benchmarks" OFF)
option(TERRAMESH_BUILD_COMPARISONS "Build benchmark comparisons against meshoptimizer/Open3D/CGAL simplification (installed by make bench)" OFF)
option(TERRAMESH_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(TERRAMESH_BUILD_GUI "Build the ImGui + GLFW console" ON)
set(TERRAMESH_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real third-party test data (scans, IMU, terrain); tests skip with a reason when absent")

include(cmake/Terramesh.cmake)

# Third-party (all Debian 12 packages; see Makefile `deps`).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(Boost REQUIRED COMPONENTS graph)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(embree 3 REQUIRED)
find_package(GDAL CONFIG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED)
# OpenMP's pool for the registration's parallel loops (GCC's libgomp); without it they start
# their own threads (common/registration/parallel.hpp).
find_package(OpenMP)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
if(TERRAMESH_BUILD_GUI)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  find_package(glfw3 REQUIRED)
  find_package(OpenGL REQUIRED)
endif()
if(TERRAMESH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(TERRAMESH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Modules are added when present, in dependency order (see docs/architecture.md).
foreach(dir
    common/core common/api common/viz common/io common/sim common/terrain common/registration
    common/localization common/planning common/estimation common/guidance
    proto db rover_server ground_app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(TERRAMESH_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
