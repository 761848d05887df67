# Scenario files, traffic model, world, truth and the live schedule of the simulator.
cooptraj_add_unit_test(test_sim_core
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_scenario.cpp ${CMAKE_CURRENT_LIST_DIR}/test_traffic.cpp
    ${CMAKE_CURRENT_LIST_DIR}/test_live_pacer.cpp
  LIBS cooptraj::sim)

# The generated freeway against its analytic geometry, through the world model.
cooptraj_add_unit_test(test_sim_freeway
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_freeway.cpp
  LIBS cooptraj::sim cooptraj::worldmodel)
target_include_directories(test_sim_freeway PRIVATE ${PROJECT_SOURCE_DIR}/tests/worldmodel)
cooptraj_add_integration_test(test_sim_program
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_program.cpp
  LIBS cooptraj::metrics cooptraj::capture cooptraj::lidar_io cooptraj::can_io yaml-cpp nlohmann_json::nlohmann_json
  TIMEOUT 300)
add_dependencies(test_sim_program cooptraj-sim edge_agent cooptraj-tools)

# Urban traffic on a synthetic city grid (OpenDRIVE) and the real Karlsruhe Lanelet2 network.
cooptraj_add_unit_test(test_sim_urban_traffic
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_urban_traffic.cpp
  LIBS cooptraj::sim cooptraj::worldmodel cooptraj::map_file)
target_include_directories(test_sim_urban_traffic PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
