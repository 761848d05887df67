# cooptraj_sim_sensors: the simulator's GNSS/INS and CAN output encoders, the
# inverse of the edge_agent parsers (cooptraj::gnss, cooptraj::can): OXTS-style
# INS CSV, NovAtel INSPVAX / BESTPOS / CORRIMUDATA (ASCII + binary), NMEA
# GGA / RMC / HDT, DBC frames and candump lines. Pure: no files, no sockets.
add_library(cooptraj_sim_sensors
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gnss_encoders.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/can_encoder.cpp)
add_library(cooptraj::sim_sensors ALIAS cooptraj_sim_sensors)
target_link_libraries(cooptraj_sim_sensors PUBLIC cooptraj::sim_scene cooptraj::gnss cooptraj::can)
cooptraj_set_warnings(cooptraj_sim_sensors)
