<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cooptraj_msgs</name>
  <version>0.1.0</version>
  <description>CoopTraj's DDS messages (detections, ego and vehicle state, tracks, agent status, camera frames)
    for ROS 2: field for field the types of idl/cooptraj_msgs.idl, so ROS 2 nodes, ros2 bag and Foxglove decode
    CoopTraj's topics and bags.</description>
  <maintainer email="cooptraj@example.org">CoopTraj</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
