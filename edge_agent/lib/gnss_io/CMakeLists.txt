# cooptraj::gnss_io — GNSS byte sources (serial/termios, UDP, TCP client, pcap
# via cooptraj::capture, log file, memory) and the ROS 1 NavSatFix/Imu bag reader.
add_library(cooptraj_gnss_io
  src/byte_source.cpp
  src/serial_source.cpp
  src/socket_sources.cpp
  src/tcp_reassembler.cpp
  src/pcap_source.cpp
  src/rosbag_reader.cpp
  src/rosbag_raw.cpp)
add_library(cooptraj::gnss_io ALIAS cooptraj_gnss_io)
target_include_directories(cooptraj_gnss_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Debian's ROS 1 packages (librosbag-storage-dev, libsensor-msgs-dev) install
# their headers under /usr/include with a few in per-package folders.
# rosbag_raw.cpp is the only file that includes them; it is C++17 because those
# headers use std::allocator<void>::rebind, removed in C++20.
set_source_files_properties(src/rosbag_raw.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
target_include_directories(cooptraj_gnss_io SYSTEM PRIVATE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils /usr/include/rcutils
  /usr/include/ament_index_cpp)
target_link_libraries(cooptraj_gnss_io
  PUBLIC cooptraj::gnss cooptraj::common
  PRIVATE cooptraj::capture rosbag_storage roscpp_serialization rostime cpp_common console_bridge class_loader)
cooptraj_set_warnings(cooptraj_gnss_io)
