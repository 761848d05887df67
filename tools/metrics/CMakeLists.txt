# Evaluation metrics: CLEAR MOT, HOTA, RMSE by range, the KITTI tracking
# protocol, the simulator's ground-truth tables and the accuracy of detections
# against them (detection_eval.hpp), and detection on KITTI object frames
# (kitti_detection.hpp; the KITTI calibration and box conversions come from
# tracking). Pure: parses from streams.
add_library(cooptraj_metrics
  src/kitti.cpp
  src/ground_truth.cpp
  src/track_eval.cpp
  src/table_compare.cpp
  src/detection_eval.cpp
  src/kitti_detection.cpp)
add_library(cooptraj::metrics ALIAS cooptraj_metrics)
target_include_directories(cooptraj_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_metrics PUBLIC cooptraj::common cooptraj::output cooptraj::tracking)
cooptraj_set_warnings(cooptraj_metrics)
