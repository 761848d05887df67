cooptraj_add_unit_test(test_metrics
  SOURCES test_kitti.cpp test_ground_truth.cpp test_track_eval.cpp test_table_compare.cpp
          test_detection_eval.cpp test_kitti_detection.cpp
  LIBS cooptraj::metrics)

# map eval: the static world's distances, trajectory errors, dynamic remnants, readers, JSON.
cooptraj_add_unit_test(test_map_eval
  SOURCES test_map_eval.cpp
  LIBS cooptraj::metrics nlohmann_json::nlohmann_json)

# `cooptraj-tools map eval` on a tiny map folder and simulator folder written by the test.
cooptraj_add_test(test_map_eval_cli LABEL integration
  SOURCES test_map_eval_cli.cpp
  LIBS cooptraj::hdmap nlohmann_json::nlohmann_json
  TIMEOUT 60)
target_include_directories(test_map_eval_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_map_eval_cli cooptraj-tools)
