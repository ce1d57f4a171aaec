# libFuzzer targets, one per reader (docs/io.md, "Fuzzing"). Built with TERRAMESH_BUILD_FUZZ=ON
# (clang-14 + libfuzzer-14-dev; `make fuzz`); seed corpora in corpus/<name>/, where <name> is
# the target without its fuzz_ prefix. scripts/fuzz.sh runs them.
set(TM_FUZZERS fuzz_scan_ply fuzz_scan_xyz fuzz_mesh_ply fuzz_mesh_obj fuzz_point_cloud fuzz_dem)
foreach(fuzzer ${TM_FUZZERS})
  tm_add_fuzzer(${fuzzer} SOURCES ${fuzzer}.cpp DEPS tm_io)
endforeach()
# The bag importer's readers (docs/io.md, "Robot logs").
tm_add_fuzzer(fuzz_ros2_cdr SOURCES fuzz_ros2_cdr.cpp DEPS tm_bag_import)
tm_add_fuzzer(fuzz_ros1_bag SOURCES fuzz_ros1_bag.cpp DEPS tm_bag_import)
list(APPEND TM_FUZZERS fuzz_ros2_cdr fuzz_ros1_bag)
if(TERRAMESH_BUILD_FUZZ)
  target_link_libraries(fuzz_dem PRIVATE GDAL::GDAL)  # VSIFileFromMemBuffer for /vsimem/
  add_custom_target(fuzz_all)
  add_dependencies(fuzz_all ${TM_FUZZERS})
endif()

# Regenerates the seed corpora from our own writers (normal builds only):
#   build-io/bin/tm_fuzz_make_corpus tests/fuzz/corpus
if(NOT TERRAMESH_BUILD_FUZZ)
  tm_add_executable(tm_fuzz_make_corpus SOURCES make_corpus.cpp DEPS tm_io GDAL::GDAL)
endif()
