# cooptraj::detection — pure LiDAR object detection: ROI and self-vehicle
# removal, polar-grid ground segmentation, bird's-eye grid clustering (and the
# PCL Euclidean reference), convex-hull box fitting, class, score, covariance.
# No files, sockets or middleware. PCL headers are confined to
# src/pcl_euclidean.cpp (compile time).
find_package(PCL 1.10 REQUIRED COMPONENTS common search segmentation)

# The PCL reference backend is its own small library so that PCL's include
# directories and definitions (VTK, Qt, Boost, via its imported targets) reach
# this one translation unit only.
add_library(cooptraj_detection_pcl STATIC src/pcl_euclidean.cpp)
target_include_directories(cooptraj_detection_pcl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_detection_pcl PUBLIC cooptraj::common cooptraj::lidar PRIVATE ${PCL_LIBRARIES})
cooptraj_set_warnings(cooptraj_detection_pcl)
cooptraj_match_pcl_eigen(cooptraj_detection_pcl)

add_library(cooptraj_detection
  src/config.cpp
  src/preprocess.cpp
  src/ground_segmentation.cpp
  src/clustering.cpp
  src/box_fitting.cpp
  src/surface_scatter.cpp
  src/beam_profile.cpp
  src/side_by_side.cpp
  src/detector.cpp)
add_library(cooptraj::detection ALIAS cooptraj_detection)
target_include_directories(cooptraj_detection PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_detection PUBLIC cooptraj::common cooptraj::config cooptraj::lidar
  PRIVATE cooptraj_detection_pcl)
cooptraj_set_warnings(cooptraj_detection)
