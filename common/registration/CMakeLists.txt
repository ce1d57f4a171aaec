tm_add_library(tm_registration
  SOURCES feature_cloud.cpp kdtree.cpp features.cpp rigid_fit.cpp health.cpp icp.cpp
          spin_image.cpp
  DEPS tm_core Eigen3::Eigen
  PRIVATE_DEPS nanoflann::nanoflann)
if(OpenMP_CXX_FOUND)
  target_link_libraries(tm_registration PRIVATE OpenMP::OpenMP_CXX)
endif()
