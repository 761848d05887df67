# cooptraj::ros1: the ROS 1 bag adapter on the shared robot_localization bag
# (../shared/data/rosbag1) and on small bags written by python3-rosbag.
cooptraj_add_integration_test(test_ros1_bag
  SOURCES test_ros1_bag.cpp
  LIBS cooptraj::ros1)
target_include_directories(test_ros1_bag PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
