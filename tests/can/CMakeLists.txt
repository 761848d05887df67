# CAN: pure decoding (candump, cannelloni, DBC, decoder, vehicle state), the
# CanBus adapters, the real DBCs / Ford Fusion logs, and libFuzzer harnesses.
cooptraj_add_unit_test(test_can
  SOURCES test_candump.cpp test_cannelloni.cpp test_dbc.cpp test_vehicle_state.cpp
  LIBS cooptraj::can)
cooptraj_add_unit_test(test_can_bus SOURCES test_can_bus.cpp test_udp_can_bus.cpp LIBS cooptraj::can_io)
cooptraj_add_unit_test(test_can_encoder SOURCES test_can_encoder.cpp LIBS cooptraj::can)
cooptraj_add_integration_test(test_can_real_data SOURCES test_can_real_data.cpp LIBS cooptraj::can)

set(can_src ${PROJECT_SOURCE_DIR}/edge_agent/lib/can/src)
set(can_inc ${PROJECT_SOURCE_DIR}/edge_agent/lib/can/include)
cooptraj_add_fuzzer(fuzz_candump
  SOURCES fuzz_candump.cpp ${can_src}/candump.cpp ${can_src}/frame.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/stamp_source.cpp
  INCLUDES ${can_inc}
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/candump
  SECONDS 5)
cooptraj_add_fuzzer(fuzz_cannelloni
  SOURCES fuzz_cannelloni.cpp ${can_src}/cannelloni.cpp ${can_src}/frame.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/stamp_source.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${can_inc}
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/cannelloni
  SECONDS 5)
cooptraj_add_fuzzer(fuzz_dbc
  SOURCES fuzz_dbc.cpp ${can_src}/dbc.cpp ${can_src}/decoder.cpp ${can_src}/frame.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/stamp_source.cpp
  INCLUDES ${can_inc}
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/dbc
  SECONDS 5)

# The decode-can subcommand in process (its source compiled into the test;
# edge_agent's main registers the same function).
cooptraj_add_unit_test(test_cmd_decode_can
  SOURCES test_cmd_decode_can.cpp ${PROJECT_SOURCE_DIR}/edge_agent/app/cmd_decode_can.cpp
  LIBS cooptraj::can cooptraj::log cooptraj::app CLI11::CLI11)
target_include_directories(test_cmd_decode_can PRIVATE ${PROJECT_SOURCE_DIR}/edge_agent/app)
