tm_add_library(tm_core
  SOURCES check.cpp error.cpp pose.cpp spherical.cpp scan.cpp text.cpp triangle_mesh.cpp
  DEPS Eigen3::Eigen)
