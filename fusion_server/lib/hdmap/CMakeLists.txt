# HD point-cloud map building (paper section "HD map"): the map builder (NDT
# scan-to-map matching, the pose filter that fuses its odometry with GNSS/INS,
# keyframe selection, dynamic-object removal), voxel
# aggregation into Autoware-style tiles and the binary PCD / metadata texts.
# Pure: plain data and streams, no files, no DDS; run by `cooptraj-tools map`.
add_library(cooptraj_hdmap
  src/pose_filter.cpp
  src/tile_map.cpp
  src/pcd.cpp
  src/dynamic_filter.cpp
  src/trajectory_file.cpp
  src/map_builder.cpp)
add_library(cooptraj::hdmap ALIAS cooptraj_hdmap)

# PCL's NDT is its own small library so that PCL's include directories and
# definitions reach src/scan_matcher.cpp only (as in detection).
find_package(PCL 1.10 REQUIRED COMPONENTS common filters registration)
add_library(cooptraj_hdmap_ndt STATIC src/scan_matcher.cpp)
target_include_directories(cooptraj_hdmap_ndt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_hdmap_ndt PUBLIC cooptraj::common Eigen3::Eigen PRIVATE ${PCL_LIBRARIES})
cooptraj_set_warnings(cooptraj_hdmap_ndt)
cooptraj_match_pcl_eigen(cooptraj_hdmap_ndt)
# PCL 1.13's NDT instantiates Eigen's JacobiSVD in a way GCC 12 flags as maybe-uninitialized (in Eigen, not here).
target_compile_options(cooptraj_hdmap_ndt PRIVATE -Wno-maybe-uninitialized)
target_include_directories(cooptraj_hdmap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_hdmap
  PUBLIC cooptraj::common cooptraj::config Eigen3::Eigen cooptraj_hdmap_ndt
  PRIVATE cooptraj::postprocess fmt::fmt)
cooptraj_set_warnings(cooptraj_hdmap)
