cooptraj_add_unit_test(test_pcap_reader SOURCES test_pcap_reader.cpp LIBS cooptraj::capture)
cooptraj_add_unit_test(test_pcap_writer SOURCES test_pcap_writer.cpp LIBS cooptraj::capture)

# Fuzzer: bytes -> pcap / pcapng (the capture library's own record reader,
# resync past damaged records included) -> frames -> the GNSS TCP reassembler,
# seeded with small captures of each link type and the shared lidar / GNSS
# captures (cut to MAX_LEN: the file header and first records). The reader
# logs damaged records through cooptraj::log, so its source and spdlog come in.
set(_capture ${PROJECT_SOURCE_DIR}/edge_agent/lib/capture)
cooptraj_add_fuzzer(fuzz_pcap
  SOURCES fuzz_pcap.cpp ${_capture}/src/pcap_reader.cpp
          ${PROJECT_SOURCE_DIR}/edge_agent/lib/gnss_io/src/tcp_reassembler.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp ${PROJECT_SOURCE_DIR}/common/log/src/logging.cpp
  INCLUDES ${_capture}/include ${PROJECT_SOURCE_DIR}/edge_agent/lib/gnss_io/include
           ${PROJECT_SOURCE_DIR}/common/log/include
  FLAGS -DSPDLOG_SHARED_LIB -DSPDLOG_COMPILED_LIB -DSPDLOG_FMT_EXTERNAL
  LIBS -lspdlog -lfmt
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/pcap
        ${COOPTRAJ_SHARED_DATA_DIR}/gnss/corrimudata.pcap
        ${COOPTRAJ_SHARED_DATA_DIR}/gnss/gpgga-gprmc-bestpos.pcap
        ${COOPTRAJ_SHARED_DATA_DIR}/lidar/velodyne_vlp16.pcap
  MAX_LEN 8192
  SECONDS 5)
