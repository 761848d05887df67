# LiDAR simulator benchmark (bench_sim_lidar): see bench_sim_lidar.cpp.
if(TARGET cooptraj::sim_lidar)
  cooptraj_add_benchmark(bench_sim_lidar
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_sim_lidar.cpp
    LIBS cooptraj::sim_lidar)
endif()
