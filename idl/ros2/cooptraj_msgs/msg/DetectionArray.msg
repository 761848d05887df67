# All boxes of one LiDAR rotation with the agent's pose at capture time.
MessageHeader header
Pose3D sensor_pose               # T_map_lidar at header.sensor_stamp_ns
DetectedBox[] boxes
