# cooptraj::sim_lidar — the simulated Velodyne VLP-32C: ray casting into a
# SceneSnapshot and real 1206-byte data packets (see lidar_sim.hpp). Pure.
add_library(cooptraj_sim_lidar ${CMAKE_CURRENT_LIST_DIR}/src/lidar_sim.cpp)
add_library(cooptraj::sim_lidar ALIAS cooptraj_sim_lidar)
target_link_libraries(cooptraj_sim_lidar PUBLIC cooptraj::sim_scene cooptraj::lidar)
cooptraj_set_warnings(cooptraj_sim_lidar)
