# Registration benchmarks (docs/bench/registration.md) and the convergence-basin table
# (docs/results/registration.md). Open3D is a comparison only: found and linked when
# TERRAMESH_BUILD_COMPARISONS is ON (installed by `make bench`).
tm_add_benchmark(registration_bench
  SOURCES registration_bench.cpp
  DEPS tm_registration tm_sim)
tm_add_benchmark(registration_basin
  SOURCES registration_basin.cpp
  DEPS tm_registration tm_sim)
if(TERRAMESH_BUILD_BENCH AND TERRAMESH_BUILD_COMPARISONS)
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    foreach(t registration_bench registration_basin)
      target_link_libraries(${t} PRIVATE Open3D::Open3D)
      target_compile_definitions(${t} PRIVATE TERRAMESH_HAVE_OPEN3D=1)
    endforeach()
    # omp_get_max_threads: Open3D's thread count (OMP_NUM_THREADS), checked by each benchmark.
    target_link_libraries(registration_bench PRIVATE OpenMP::OpenMP_CXX)
  else()
    message(WARNING "registration benchmarks: Open3D not found, comparisons skipped")
  endif()
endif()
