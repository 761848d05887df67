# cooptraj::gnss_io — GNSS byte sources (serial/termios, UDP, TCP client, pcap
# via cooptraj::capture, log file, memory) and the ROS 1 NavSatFix/Imu bag
# reader (over cooptraj::ros1).
add_library(cooptraj_gnss_io
  src/byte_source.cpp
  src/serial_source.cpp
  src/socket_sources.cpp
  src/tcp_reassembler.cpp
  src/pcap_source.cpp
  src/rosbag_reader.cpp)
add_library(cooptraj::gnss_io ALIAS cooptraj_gnss_io)
target_include_directories(cooptraj_gnss_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_gnss_io
  PUBLIC cooptraj::gnss cooptraj::common
  PRIVATE cooptraj::capture cooptraj::ros1)
cooptraj_set_warnings(cooptraj_gnss_io)
