# Scenario files, traffic model, world and truth of the simulator.
cooptraj_add_unit_test(test_sim_core
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_scenario.cpp ${CMAKE_CURRENT_LIST_DIR}/test_traffic.cpp
  LIBS cooptraj::sim)
