# The bag importer (docs/io.md, "Robot logs"): ROS 1 bags through Debian's rosbag storage library
# and message packages, ROS 2 .db3 bags through SQLite and a typed CDR reader. The only target that
# includes ROS headers (tests/architecture/check_layers.py); its public header has plain types.
# Debian ships no CMake config for the ROS 1 libraries: include folders and libraries by name
# (DEBIAN-NOTES.md). tm_ros1_sdk carries them for the tests that write bags with rosbag's API.
add_library(tm_ros1_sdk INTERFACE)
target_include_directories(tm_ros1_sdk SYSTEM INTERFACE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils /usr/include/rcutils
  /usr/include/ament_index_cpp)
target_link_libraries(tm_ros1_sdk INTERFACE rosbag_storage roscpp_serialization rostime
  cpp_common console_bridge class_loader ament_index_cpp rcpputils rcutils boost_filesystem)

tm_add_library(tm_bag_import
  SOURCES bag_common.cpp ros1_bag.cpp ros2_bag.cpp ros2_cdr.cpp point_cloud2.cpp
  DEPS tm_core
  PRIVATE_DEPS tm_ros1_sdk SQLite::SQLite3)
# ROS 1's message headers need C++17 (std::allocator<void>::rebind is gone in C++20); only this
# translation unit includes them, and it sees no C++20-only header.
set_source_files_properties(ros1_bag.cpp PROPERTIES COMPILE_OPTIONS "-std=gnu++17")
