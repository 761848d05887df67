# cooptraj_sim: scenario files, the road (freeway.hpp: analytic geometry and its Lanelet2 map) and its traffic (IDM + MOBIL),
# the urban traffic on a map's lane graph (urban_traffic.hpp: routes, junctions first come first served, turn movements), the
# static clutter, the scene each sensor sees, the ground-truth rows and the live schedule (live_pacer.hpp).
add_library(cooptraj_sim
  ${CMAKE_CURRENT_LIST_DIR}/src/scenario.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/traffic.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/urban_traffic.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/pedestrians.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/world.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/freeway.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/live_pacer.cpp)
add_library(cooptraj::sim ALIAS cooptraj_sim)
target_link_libraries(cooptraj_sim PUBLIC cooptraj::sim_scene cooptraj::config cooptraj::worldmodel cooptraj::geodesy
  PRIVATE fmt::fmt)
cooptraj_set_warnings(cooptraj_sim)

# The program. Needs the LiDAR and sensor encoder modules (lidar.cmake, sensors.cmake).
add_executable(cooptraj-sim ${CMAKE_CURRENT_LIST_DIR}/app/main.cpp ${CMAKE_CURRENT_LIST_DIR}/app/sim_runner.cpp)
target_link_libraries(cooptraj-sim PRIVATE cooptraj::sim cooptraj::sim_lidar cooptraj::sim_sensors cooptraj::capture
  cooptraj::lidar_io cooptraj::map_file cooptraj::app CLI11::CLI11 fmt::fmt spdlog::spdlog yaml-cpp)
target_compile_definitions(cooptraj-sim PRIVATE
  COOPTRAJ_SIM_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/sim/scenarios")
cooptraj_set_warnings(cooptraj-sim)
