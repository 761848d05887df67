# cooptraj_can: pure CAN decoding. candump log lines, cannelloni datagrams, DBC databases, signal
# decoding, DBC encoding (the simulator's inverse) and the signals -> VehicleState
# mapping. No sockets, no files.
add_library(cooptraj_can src/frame.cpp src/candump.cpp src/cannelloni.cpp src/dbc.cpp src/decoder.cpp src/encoder.cpp
  src/vehicle_state.cpp)
add_library(cooptraj::can ALIAS cooptraj_can)
target_include_directories(cooptraj_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_can PUBLIC cooptraj::common cooptraj::config)
cooptraj_set_warnings(cooptraj_can)
