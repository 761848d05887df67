# cooptraj_tracking: the pure multi-object tracker (Kalman filter, Hungarian
# association, track management) and the KITTI tracking formats.
add_library(cooptraj_tracking
  src/motion_model.cpp
  src/tracker.cpp
  src/tracker_config.cpp
  src/kitti.cpp)
add_library(cooptraj::tracking ALIAS cooptraj_tracking)
target_include_directories(cooptraj_tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# config: only for bind(config::Node&, TrackerConfig&) (YAML nodes, no files).
target_link_libraries(cooptraj_tracking PUBLIC cooptraj::common cooptraj::config Eigen3::Eigen)
cooptraj_set_warnings(cooptraj_tracking)
