# cooptraj::sensor_bag — raw sensor streams into and out of rosbag2 bags:
#   raw_messages    - pure CDR of can_msgs/msg/Frame and cooptraj_msgs/msg/RawBytes
#                     (msg/RawBytes.msg is the ROS definition of the latter)
#   sensor_recorder - thread-safe recorder of Velodyne packets, GNSS byte chunks and
#                     CAN frames over a cooptraj::bag::BagWriter
#   bag_sources     - replay of such bags into the driver seams (gnss_io::ByteSource,
#                     can_io::CanBus); LiDAR replays through lidar_io::Rosbag2PacketSource.
add_library(cooptraj_sensor_bag src/raw_messages.cpp src/sensor_recorder.cpp src/bag_sources.cpp)
add_library(cooptraj::sensor_bag ALIAS cooptraj_sensor_bag)
target_include_directories(cooptraj_sensor_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_sensor_bag
  PUBLIC cooptraj::bag cooptraj::lidar cooptraj::lidar_io cooptraj::gnss_io cooptraj::can cooptraj::can_io
         cooptraj::common)
cooptraj_set_warnings(cooptraj_sensor_bag)
