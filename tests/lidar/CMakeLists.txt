# Lidar tests: decoding (golden nebula VLP-32C, VLP-16 / HDL-32E pcaps), rotation
# assembly, deskew, codecs, sources (UDP loopback, pcap, rosbag2, ROS 1) and fuzzers
# (Velodyne packets, PCD, KITTI .bin).
cooptraj_add_unit_test(test_lidar_decode
  SOURCES test_velodyne_decoder.cpp test_rotation_deskew.cpp test_codecs.cpp
  LIBS cooptraj::lidar cooptraj::lidar_io)
cooptraj_add_integration_test(test_lidar_io
  SOURCES test_lidar_sources.cpp test_lidar_golden.cpp
  LIBS cooptraj::lidar cooptraj::lidar_io)
target_include_directories(test_lidar_io PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

set(_lidar ${PROJECT_SOURCE_DIR}/edge_agent/lib/lidar)
cooptraj_add_fuzzer(fuzz_velodyne
  SOURCES ${_lidar}/src/velodyne_decoder.cpp ${_lidar}/src/calibration_defaults.cpp
          ${_lidar}/src/rotation_assembler.cpp ${_lidar}/src/velodyne_scan_cdr.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp fuzz_velodyne.cpp
  INCLUDES ${_lidar}/include
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/velodyne
  SECONDS 5)
# PCD: small files of each DATA kind and field layout, and the real clouds
# (cut to MAX_LEN: the header and the first points).
set(_pcd_data ${COOPTRAJ_SHARED_DATA_DIR}/pointclouds/autoware_ground_segmentation_test.pcd
              ${COOPTRAJ_SHARED_DATA_DIR}/lidar/vlp32c_nebula/1713492677464078412_decoded_ground_truth.pcd)
cooptraj_add_fuzzer(fuzz_pcd
  SOURCES fuzz_pcd.cpp ${_lidar}/src/pcd.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${_lidar}/include
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/pcd ${_pcd_data}
  MAX_LEN 8192
  SECONDS 5)
cooptraj_add_fuzzer(fuzz_kitti
  SOURCES fuzz_kitti.cpp ${_lidar}/src/kitti.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${_lidar}/include
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/kitti ${COOPTRAJ_SHARED_DATA_DIR}/pointclouds/kitti_object/velodyne/000000.bin
  MAX_LEN 4096
  SECONDS 5)
