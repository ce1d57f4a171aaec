tm_add_library(tm_localization
  SOURCES scan_map.cpp visible_submap.cpp localizer.cpp global_localizer.cpp assembly.cpp
    fix_gate.cpp health_policy.cpp
  DEPS tm_core tm_registration Eigen3::Eigen
  PRIVATE_DEPS CGAL::CGAL)
