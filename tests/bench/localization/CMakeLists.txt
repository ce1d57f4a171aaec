# The kidnapped-rover study (docs/results/localization.md): our global localiser on the simulated
# world and the ERC MarsYard heightmap, beside Open3D's FPFH + RANSAC (comparisons only).
tm_add_benchmark(kidnapped_study
  SOURCES kidnapped_study.cpp
  DEPS tm_localization tm_registration tm_sim tm_io tm_test_support)
if(TERRAMESH_BUILD_BENCH AND TERRAMESH_BUILD_COMPARISONS)
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    target_link_libraries(kidnapped_study PRIVATE Open3D::Open3D)
    target_compile_definitions(kidnapped_study PRIVATE TERRAMESH_HAVE_OPEN3D=1)
  else()
    message(WARNING "kidnapped_study: Open3D not found, the FPFH + RANSAC baseline is skipped")
  endif()
endif()
