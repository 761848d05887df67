# cooptraj::lidar — pure lidar code: Velodyne packet decoding, calibration,
# rotation assembly, deskew, PCD / KITTI / VelodyneScan-CDR codecs. No files,
# sockets or middleware: everything works on bytes and streams.
add_library(cooptraj_lidar
  src/calibration_defaults.cpp
  src/calibration_yaml.cpp
  src/velodyne_decoder.cpp
  src/rotation_assembler.cpp
  src/deskew.cpp
  src/pcd.cpp
  src/kitti.cpp
  src/velodyne_scan_cdr.cpp)
add_library(cooptraj::lidar ALIAS cooptraj_lidar)
target_include_directories(cooptraj_lidar PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_lidar PUBLIC cooptraj::common PRIVATE yaml-cpp)
cooptraj_set_warnings(cooptraj_lidar)
