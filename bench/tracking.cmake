# Benchmarks of the tracker module: tracker_kitti_fps over the KITTI PointRCNN
# detections (with a greedy-association baseline) and the assignment solvers.
if(NOT DEFINED COOPTRAJ_SHARED_DATA_DIR)
  set(COOPTRAJ_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data)
endif()
cooptraj_add_benchmark(bench_tracking
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_tracking.cpp
  LIBS cooptraj::tracking nlohmann_json::nlohmann_json)
target_compile_definitions(bench_tracking PRIVATE
  COOPTRAJ_SHARED_DATA_DIR="${COOPTRAJ_SHARED_DATA_DIR}"
  COOPTRAJ_BENCH_EXTRA_DIR="${CMAKE_BINARY_DIR}/bench/extra")
