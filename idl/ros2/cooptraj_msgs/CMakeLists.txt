# cooptraj_msgs for ROS 2 (colcon build in a ROS 2 workspace; not part of CoopTraj's own build).
# The .msg files mirror idl/cooptraj_msgs.idl field for field; tests/dds/test_ros2_msgs.cpp checks them.
cmake_minimum_required(VERSION 3.8)
project(cooptraj_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/MessageHeader.msg
  msg/Pose3D.msg
  msg/DetectedBox.msg
  msg/DetectionArray.msg
  msg/EgoState.msg
  msg/CanSignal.msg
  msg/VehicleState.msg
  msg/TrackedObject.msg
  msg/TrackArray.msg
  msg/AgentStatus.msg
  msg/CompressedImage.msg)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
