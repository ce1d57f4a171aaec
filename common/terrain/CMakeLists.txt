tm_add_library(tm_terrain
  SOURCES delaunay.cpp shadow_filter.cpp shadow_truth.cpp decimation.cpp
    quadric_decimation.cpp mesh_distance.cpp pipeline.cpp
  DEPS tm_core
  PRIVATE_DEPS CGAL::CGAL)

# Pictures of scan meshes (common/viz); used by ground_app's mesh and reproduce commands.
if(TARGET tm_viz)
  tm_add_library(tm_terrain_viz
    SOURCES mesh_picture.cpp
    DEPS tm_terrain tm_viz)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/composite.cmake OPTIONAL)
