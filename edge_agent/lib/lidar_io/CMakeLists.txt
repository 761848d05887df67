# cooptraj::lidar_io — adapters around cooptraj::lidar: packet sources (UDP,
# pcap / pcapng replay, rosbag2 VelodyneScan over cooptraj::bag, memory), the
# ROS 1 PointCloud2 bag reader (over cooptraj::ros1), PCD / KITTI / calibration
# file helpers and a UDP sink (live streaming of simulated packets).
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
  PRIVATE cooptraj::capture cooptraj::bag cooptraj::ros1 cooptraj::log)
cooptraj_set_warnings(cooptraj_lidar_io)
