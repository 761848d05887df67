# HD map building: the map builder on a synthetic corridor, the pose filter on synthetic drives, keyframes, voxel tiles and PCD files in memory.
cooptraj_add_unit_test(test_hdmap
  SOURCES test_pose_filter.cpp test_tile_map.cpp test_dynamic_filter.cpp test_trajectory_file.cpp
    test_map_builder.cpp
  LIBS cooptraj::hdmap)

# Fuzzer: bytes -> map PCD reader (and its writer, round trip), seeded with
# small files and the real clouds (cut to MAX_LEN: the header, the first points).
set(_hdmap ${PROJECT_SOURCE_DIR}/fusion_server/lib/hdmap)
cooptraj_add_fuzzer(fuzz_map_pcd
  SOURCES fuzz_map_pcd.cpp ${_hdmap}/src/pcd.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${_hdmap}/include
  LIBS -lfmt
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/pcd
        ${COOPTRAJ_SHARED_DATA_DIR}/pointclouds/autoware_ground_segmentation_test.pcd
        ${COOPTRAJ_SHARED_DATA_DIR}/lidar/vlp32c_nebula/1713492677464078412_decoded_ground_truth.pcd
  MAX_LEN 8192
  SECONDS 5)
