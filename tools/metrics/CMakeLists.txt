# Evaluation metrics: CLEAR MOT, HOTA, RMSE by range, the KITTI tracking
# protocol, the simulator's ground-truth tables and the accuracy of detections
# against them (detection_eval.hpp). Pure: parses from streams.
add_library(cooptraj_metrics
  src/kitti.cpp
  src/ground_truth.cpp
  src/track_eval.cpp
  src/table_compare.cpp
  src/detection_eval.cpp)
add_library(cooptraj::metrics ALIAS cooptraj_metrics)
target_include_directories(cooptraj_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_metrics PUBLIC cooptraj::common cooptraj::output)
cooptraj_set_warnings(cooptraj_metrics)
