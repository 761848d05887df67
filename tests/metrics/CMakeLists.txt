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

# Fuzzer: bytes -> every truth-table reader (ground truth, truth vehicles /
# agents, clutter, detections), seeded with one small table of each.
set(_metrics ${PROJECT_SOURCE_DIR}/tools/metrics)
cooptraj_add_fuzzer(fuzz_truth_tables
  SOURCES fuzz_truth_tables.cpp ${_metrics}/src/detection_eval.cpp ${_metrics}/src/ground_truth.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/csv.cpp ${PROJECT_SOURCE_DIR}/common/core/src/messages.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp ${PROJECT_SOURCE_DIR}/common/core/src/geometry.cpp
  INCLUDES ${_metrics}/include ${PROJECT_SOURCE_DIR}/fusion_server/lib/output/include /usr/include/eigen3
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/truth
  MAX_LEN 4096
  SECONDS 5)

# eval --map: turn movements per approach on a synthetic city grid (OpenDRIVE).
cooptraj_add_unit_test(test_turn_counts
  SOURCES test_turn_counts.cpp ${PROJECT_SOURCE_DIR}/tools/app/turn_counts.cpp
  LIBS cooptraj::metrics cooptraj::worldmodel nlohmann_json::nlohmann_json)
target_include_directories(test_turn_counts PRIVATE ${PROJECT_SOURCE_DIR}/tools/app ${PROJECT_SOURCE_DIR}/tests/support)
