# LiDAR simulator tests: packets, geometry against the project's decoder,
# timing, occlusion, rolling shutter, determinism (unit); pcap round trip
# through PcapReader and UDP loopback streaming (integration).
cooptraj_add_unit_test(test_lidar_sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_lidar_sim.cpp
  LIBS cooptraj::sim_lidar cooptraj::lidar)
cooptraj_add_integration_test(test_lidar_sim_io
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_lidar_sim_io.cpp
  LIBS cooptraj::sim_lidar cooptraj::lidar cooptraj::lidar_io cooptraj::capture)
