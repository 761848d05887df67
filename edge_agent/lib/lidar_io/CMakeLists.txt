# cooptraj::lidar_io — adapters around cooptraj::lidar: packet sources (UDP,
# pcap / pcapng replay, rosbag2 VelodyneScan over cooptraj::bag, memory), the
# ROS 1 PointCloud2 bag reader, PCD / KITTI / calibration file helpers and a UDP
# sink (live streaming of simulated packets).
add_library(cooptraj_lidar_io
  src/packet_source.cpp
  src/udp_packet_source.cpp
  src/udp_packet_sink.cpp
  src/pcap_packet_source.cpp
  src/rosbag2_velodyne.cpp
  src/rosbag1_pointcloud.cpp
  src/cloud_files.cpp)
add_library(cooptraj::lidar_io ALIAS cooptraj_lidar_io)
target_include_directories(cooptraj_lidar_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_lidar_io PUBLIC cooptraj::lidar cooptraj::common
  PRIVATE cooptraj::capture cooptraj::bag)

# ROS 1 bag storage (Debian packages librosbag-storage-dev, libsensor-msgs-dev):
# its headers need these extra include directories under the system include dir.
set(_ros1_include_root /usr/include)
target_include_directories(cooptraj_lidar_io SYSTEM PRIVATE
  ${_ros1_include_root}/pluginlib ${_ros1_include_root}/class_loader ${_ros1_include_root}/rcpputils
  ${_ros1_include_root}/rcutils ${_ros1_include_root}/ament_index_cpp)
target_link_libraries(cooptraj_lidar_io PRIVATE
  rosbag_storage roscpp_serialization rostime cpp_common console_bridge class_loader)
cooptraj_set_warnings(cooptraj_lidar_io)
# The ROS 1 message headers use std::allocator<void>::rebind, removed in C++20:
# this one translation unit is compiled as C++17 (its header is C++17-clean).
set_source_files_properties(src/rosbag1_pointcloud.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
