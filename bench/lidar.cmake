# Lidar decoding benchmarks (bench_lidar): see bench_lidar.cpp.
if(TARGET cooptraj::lidar)
  cooptraj_add_benchmark(bench_lidar
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_lidar.cpp
    LIBS cooptraj::lidar)
  target_compile_definitions(bench_lidar PRIVATE
    COOPTRAJ_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()
