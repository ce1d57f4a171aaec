# Terrain benchmarks (docs/bench/terrain.md). The comparison libraries (meshoptimizer, CGAL's
# Surface_mesh_simplification) are built in only with TERRAMESH_BUILD_COMPARISONS (make bench).
if(TERRAMESH_BUILD_BENCH AND TARGET tm_sim)
  set(_tm_terrain_bench_sources terrain_bench.cpp shadow_bench.cpp)
  set(_tm_terrain_bench_deps tm_terrain tm_sim)
  if(TERRAMESH_BUILD_COMPARISONS)
    find_package(meshoptimizer REQUIRED)
    list(APPEND _tm_terrain_bench_sources comparisons.cpp)
    # CGAL's Garland–Heckbert policies trip GCC 12's maybe-uninitialized inside Eigen headers.
    set_source_files_properties(comparisons.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
    list(APPEND _tm_terrain_bench_deps meshoptimizer::meshoptimizer CGAL::CGAL)
  endif()
  tm_add_benchmark(bench_terrain
    SOURCES ${_tm_terrain_bench_sources}
    DEPS ${_tm_terrain_bench_deps})
endif()
