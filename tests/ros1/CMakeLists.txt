# cooptraj::ros1: the ROS 1 bag adapter on the shared robot_localization bag
# (../shared/data/rosbag1) and on small bags written by python3-rosbag.
cooptraj_add_integration_test(test_ros1_bag
  SOURCES test_ros1_bag.cpp
  LIBS cooptraj::ros1)
target_include_directories(test_ros1_bag PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# Fuzzer: bytes -> a ROS 1 bag (rosbag_storage, not instrumented) -> the
# adapter's NavSatFix / Imu / PointCloud2 conversion; seeded with small bags
# (uncompressed, bz2, lz4) written by python3-rosbag. C++17 as the adapter.
cooptraj_add_fuzzer(fuzz_ros1_bag
  SOURCES fuzz_ros1_bag.cpp ${PROJECT_SOURCE_DIR}/edge_agent/lib/ros1/src/bag.cpp
          ${PROJECT_SOURCE_DIR}/edge_agent/lib/ros1/src/bag_layout.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/edge_agent/lib/ros1/include /usr/include/pluginlib /usr/include/class_loader
           /usr/include/rcpputils /usr/include/rcutils /usr/include/ament_index_cpp
  FLAGS -std=c++17
  LIBS -lrosbag_storage -lroscpp_serialization -lrostime -lcpp_common -lconsole_bridge -lclass_loader -lbz2 -lroslz4
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/ros1
  MAX_LEN 8192
  SECONDS 5)
