# HD map building: the map builder on a synthetic corridor, the pose filter on synthetic drives, keyframes, voxel tiles and PCD files in memory.
cooptraj_add_unit_test(test_hdmap
  SOURCES test_pose_filter.cpp test_tile_map.cpp test_dynamic_filter.cpp test_trajectory_file.cpp
    test_map_builder.cpp
  LIBS cooptraj::hdmap)
