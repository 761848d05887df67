# cooptraj::sim_sensors: GNSS/INS and CAN encoders round-tripped through the
# edge_agent parsers, and `edge_agent decode-can` on a simulated log with the
# shipped DBC (the subcommand's source compiled in, as tests/can does).
cooptraj_add_unit_test(test_sim_sensors
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_sensors_gnss.cpp ${CMAKE_CURRENT_LIST_DIR}/test_sim_sensors_can.cpp
  LIBS cooptraj::sim_sensors cooptraj::config)
cooptraj_add_unit_test(test_sim_sensors_decode_can
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_sensors_decode_can.cpp
          ${PROJECT_SOURCE_DIR}/edge_agent/app/cmd_decode_can.cpp
  LIBS cooptraj::sim_sensors cooptraj::log cooptraj::app CLI11::CLI11)
target_include_directories(test_sim_sensors_decode_can PRIVATE ${PROJECT_SOURCE_DIR}/edge_agent/app)
