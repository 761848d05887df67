# HD point-cloud map building (paper section "HD map"): the pose filter that
# fuses scan-matching odometry with GNSS/INS, keyframe selection, voxel
# aggregation into Autoware-style tiles and the binary PCD / metadata texts.
# Pure: plain data and streams, no files, no DDS; run by `cooptraj-tools map`.
add_library(cooptraj_hdmap
  src/pose_filter.cpp
  src/tile_map.cpp
  src/pcd.cpp
  src/dynamic_filter.cpp
  src/trajectory_file.cpp)
add_library(cooptraj::hdmap ALIAS cooptraj_hdmap)
target_include_directories(cooptraj_hdmap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_hdmap
  PUBLIC cooptraj::common Eigen3::Eigen
  PRIVATE cooptraj::postprocess fmt::fmt)
cooptraj_set_warnings(cooptraj_hdmap)
