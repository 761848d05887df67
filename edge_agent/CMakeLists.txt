# edge_agent: pure libraries and adapters (lib/<module>/) and the program (app/).
#   capture   - adapter: pcap / pcapng reader (UDP datagrams, TCP segments)
#   lidar     - pure: Velodyne decoding, calibration, rotations, deskew, PCD / KITTI
#   ros1      - adapter: ROS 1 bags (rosbag_storage) -> PointCloud2 / NavSatFix / Imu structs
#   lidar_io  - adapters: UDP, pcap, rosbag2 and ROS 1 bag sources, cloud files
#   gnss      - pure: NovAtel, NMEA, INS CSV parsing, GPS time, ego state
#   gnss_io   - adapters: serial, UDP, TCP, pcap, file, ROS 1 bag sources
#   can       - pure: candump, DBC parsing and decoding, vehicle state mapping
#   can_io    - adapters: SocketCAN, candump log replay, memory bus
#   camera    - adapter over OpenCV (V4L2 / video files), JPEG, recording
#   detection - pure: ROI, ground segmentation, clustering, box fitting (point cloud -> boxes)
#   cnn_seg   - pure: Apollo-style CNN segmentation (feature map, OpenCV DNN, cell clustering)
add_subdirectory(lib/capture)
add_subdirectory(lib/lidar)
add_subdirectory(lib/ros1)
add_subdirectory(lib/lidar_io)
add_subdirectory(lib/gnss)
add_subdirectory(lib/gnss_io)
add_subdirectory(lib/can)
add_subdirectory(lib/can_io)
add_subdirectory(lib/camera)
add_subdirectory(lib/detection)
add_subdirectory(lib/cnn_seg)
add_subdirectory(lib/sensor_bag)

add_library(cooptraj_edge lib/src/scripted_drive.cpp lib/src/frame_builder.cpp lib/src/pose_buffer.cpp
  lib/src/gnss_clock_offset.cpp
  lib/src/sensor_config.cpp lib/src/detection_stage.cpp)
add_library(cooptraj::edge ALIAS cooptraj_edge)
target_include_directories(cooptraj_edge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib/include)
target_link_libraries(cooptraj_edge PUBLIC cooptraj::common cooptraj::geodesy cooptraj::config cooptraj::detection
  cooptraj::cnn_seg cooptraj::camera cooptraj::gnss cooptraj::lidar)
cooptraj_set_warnings(cooptraj_edge)

# The agent itself (configuration, scripted and sensor agents) as a library: the
# edge_agent program runs it over DDS, cooptraj-tools' batch mode runs it offline.
add_library(cooptraj_edge_agent_runtime STATIC app/edge_agent_app.cpp app/sensor_agent.cpp app/agent_sources.cpp
  app/agent_outputs.cpp app/replay_timeline.cpp app/agent_metrics.cpp)
add_library(cooptraj::edge_agent_runtime ALIAS cooptraj_edge_agent_runtime)
target_include_directories(cooptraj_edge_agent_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(cooptraj_edge_agent_runtime PUBLIC cooptraj::edge cooptraj::app cooptraj::lidar_io
  cooptraj::gnss_io cooptraj_can_io cooptraj::can cooptraj::detection cooptraj::sensor_bag cooptraj::service)
cooptraj_set_warnings(cooptraj_edge_agent_runtime)

# detect-eval is handed over to cooptraj-tools (tools/): the agent links no simulator.
add_executable(edge_agent app/main.cpp app/cmd_run.cpp
  app/cmd_decode_lidar.cpp app/cmd_decode_gnss.cpp app/cmd_decode_can.cpp app/cmd_detect.cpp)
target_link_libraries(edge_agent PRIVATE cooptraj::edge_agent_runtime cooptraj::edge cooptraj::app cooptraj::lidar_io
  cooptraj::gnss_io cooptraj_can_io cooptraj::can cooptraj::detection CLI11::CLI11)
cooptraj_set_warnings(edge_agent)
