# Detection benchmarks (bench_detection): the whole pipeline per rotation on
# the real VLP-32C sample and on a synthetic dense rotation, each next to the
# PCL-Euclidean reference pipeline. See bench_detection.cpp.
if(TARGET cooptraj::detection)
  if(NOT DEFINED COOPTRAJ_SHARED_DATA_DIR)
    set(COOPTRAJ_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data)
  endif()
  cooptraj_add_benchmark(bench_detection
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_detection.cpp
    LIBS cooptraj::detection cooptraj::lidar cooptraj::lidar_io)
  # The synthetic scene comes from the detection tests' ray caster.
  target_include_directories(bench_detection PRIVATE ${PROJECT_SOURCE_DIR}/tests/detection)
  target_compile_definitions(bench_detection PRIVATE COOPTRAJ_SHARED_DATA_DIR="${COOPTRAJ_SHARED_DATA_DIR}")
endif()
