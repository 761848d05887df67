# GNSS/INS decoding: parsers (pure), byte sources, ROS 1 bags, the decode-gnss CLI, fuzzers.
cooptraj_add_unit_test(test_gnss
  SOURCES test_gps_time.cpp test_checksum.cpp test_framer.cpp test_novatel.cpp test_nmea.cpp
          test_ins_csv.cpp test_ego_state.cpp test_stream_decoder.cpp
  LIBS cooptraj::gnss)

cooptraj_add_integration_test(test_gnss_io
  SOURCES test_gnss_io.cpp test_gnss_captures.cpp
  LIBS cooptraj::gnss_io cooptraj::gnss)

# The decode-gnss subcommand built into a harness of its own (see decode_gnss_main.cpp).
add_executable(decode_gnss_harness decode_gnss_main.cpp ${PROJECT_SOURCE_DIR}/edge_agent/app/cmd_decode_gnss.cpp)
target_include_directories(decode_gnss_harness PRIVATE ${PROJECT_SOURCE_DIR}/edge_agent/app)
target_link_libraries(decode_gnss_harness PRIVATE cooptraj::gnss_io cooptraj::gnss cooptraj::edge cooptraj::log cooptraj::app CLI11::CLI11)
cooptraj_set_warnings(decode_gnss_harness)
cooptraj_add_integration_test(test_decode_gnss_cli SOURCES test_decode_gnss_cli.cpp LIBS cooptraj::gnss)
target_compile_definitions(test_decode_gnss_cli PRIVATE DECODE_GNSS_BIN="$<TARGET_FILE:decode_gnss_harness>")
add_dependencies(test_decode_gnss_cli decode_gnss_harness)

set(gnss_src ${PROJECT_SOURCE_DIR}/edge_agent/lib/gnss/src)
# Seed corpora: the real captures / logs (not gpsd's large .chk files, which
# would slow every run), copied into folders because libFuzzer takes folders.
set(gnss_data ${COOPTRAJ_SHARED_DATA_DIR}/gnss)
set(novatel_seeds ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds/novatel)
set(nmea_seeds ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds/nmea)
file(MAKE_DIRECTORY ${novatel_seeds} ${nmea_seeds})
foreach(f gpgga-gprmc-bestpos.pcap corrimudata.pcap bestpos-bestvel-psrdop2-sync.pcap)
  if(EXISTS ${gnss_data}/${f})
    file(COPY ${gnss_data}/${f} DESTINATION ${novatel_seeds})
  endif()
endforeach()
foreach(f nmea-rtk.log haicom-305N.log ublox-f9p-hpnmea.log)
  if(EXISTS ${gnss_data}/nmea/${f})
    file(COPY ${gnss_data}/nmea/${f} DESTINATION ${nmea_seeds})
  endif()
endforeach()
cooptraj_add_fuzzer(fuzz_novatel
  SOURCES fuzz_novatel.cpp ${gnss_src}/novatel.cpp ${gnss_src}/framer.cpp ${gnss_src}/checksum.cpp
          ${gnss_src}/gps_time.cpp ${gnss_src}/sample.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/edge_agent/lib/gnss/include
  SEEDS ${novatel_seeds}
  SECONDS 5)
cooptraj_add_fuzzer(fuzz_nmea
  SOURCES fuzz_nmea.cpp ${gnss_src}/nmea.cpp ${gnss_src}/framer.cpp ${gnss_src}/checksum.cpp
          ${gnss_src}/gps_time.cpp ${gnss_src}/sample.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/edge_agent/lib/gnss/include
  SEEDS ${nmea_seeds}
  SECONDS 5)
set(ins_csv_seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/ins_csv)
cooptraj_add_fuzzer(fuzz_ins_csv
  SOURCES fuzz_ins_csv.cpp ${gnss_src}/ins_csv.cpp ${gnss_src}/gps_time.cpp ${gnss_src}/sample.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/csv.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/edge_agent/lib/gnss/include
  SEEDS ${ins_csv_seeds}
  MAX_LEN 4096
  SECONDS 5)
