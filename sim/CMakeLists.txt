# sim/: the scenario simulator (cooptraj-sim). Pure libraries that
# turn a scenario into what real sensors emit, plus the program that writes it.
#   lidar.cmake    cooptraj_sim_lidar   - VLP-32C ray casting and packet encoding
#   sensors.cmake  cooptraj_sim_sensors - GNSS/INS and CAN message encoders
#   core.cmake     cooptraj_sim         - scenario, road, traffic, truth; the app
add_library(cooptraj_sim_scene INTERFACE)
add_library(cooptraj::sim_scene ALIAS cooptraj_sim_scene)
target_include_directories(cooptraj_sim_scene INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_sim_scene INTERFACE cooptraj::common Eigen3::Eigen)

file(GLOB COOPTRAJ_SIM_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(module_file ${COOPTRAJ_SIM_MODULES})
  include(${module_file})
endforeach()
