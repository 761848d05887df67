# cooptraj::ros1 — the ROS 1 bag adapter: Debian's rosbag_storage (packages
# librosbag-storage-dev, libsensor-msgs-dev) behind a header of plain CoopTraj
# structs (PointCloud2, NavSatFix, Imu). lidar_io and gnss_io read ROS 1 bags
# through it; nothing else includes a ROS 1 header. bag_layout.cpp checks what
# rosbag_storage would trust (record lengths, positions, index entries within
# chunks): it decompresses chunks itself, with the libraries rosbag_storage
# uses (libbz2, roslz4).
add_library(cooptraj_ros1 src/bag.cpp src/bag_layout.cpp)
add_library(cooptraj::ros1 ALIAS cooptraj_ros1)
target_include_directories(cooptraj_ros1 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Debian installs the ROS 1 headers under /usr/include, a few in per-package folders.
target_include_directories(cooptraj_ros1 SYSTEM PRIVATE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils /usr/include/rcutils
  /usr/include/ament_index_cpp)
target_link_libraries(cooptraj_ros1
  PUBLIC cooptraj::common
  PRIVATE rosbag_storage roscpp_serialization rostime cpp_common console_bridge class_loader bz2 roslz4)
# The ROS 1 message headers use std::allocator<void>::rebind, removed in C++20:
# this target's one translation unit is C++17 (its public header is C++17-clean).
set_target_properties(cooptraj_ros1 PROPERTIES CXX_STANDARD 17)
cooptraj_set_warnings(cooptraj_ros1)
