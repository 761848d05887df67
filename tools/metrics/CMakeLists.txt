# Evaluation metrics: CLEAR MOT, HOTA, RMSE by range, the KITTI tracking
# protocol, the simulator's ground-truth tables and the accuracy of detections
# against them (detection_eval.hpp), and detection on KITTI object frames
# (kitti_detection.hpp; the KITTI calibration and box conversions come from
# tracking), and of a point-cloud map build against the simulator's static
# world and trajectory truth (map_eval.hpp). Pure: parses from streams.
add_library(cooptraj_metrics
  src/kitti.cpp
  src/ground_truth.cpp
  src/track_eval.cpp
  src/table_compare.cpp
  src/detection_eval.cpp
  src/kitti_detection.cpp
  src/map_eval.cpp)
add_library(cooptraj::metrics ALIAS cooptraj_metrics)
target_include_directories(cooptraj_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_metrics PUBLIC cooptraj::common cooptraj::output cooptraj::tracking cooptraj::hdmap
  PRIVATE nlohmann_json::nlohmann_json)
cooptraj_set_warnings(cooptraj_metrics)
