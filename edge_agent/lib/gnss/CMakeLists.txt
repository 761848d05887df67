# cooptraj::gnss — pure GNSS/INS parsers: NovAtel ASCII + binary (CRC32), NMEA
# 0183 (checksum), INS CSV with a column map, GPS time / leap seconds, a
# streaming framer and the conversion of solutions to EgoState. No I/O.
add_library(cooptraj_gnss
  src/sample.cpp
  src/gps_time.cpp
  src/checksum.cpp
  src/framer.cpp
  src/novatel.cpp
  src/nmea.cpp
  src/stream_decoder.cpp
  src/ins_csv.cpp
  src/ego_state.cpp)
add_library(cooptraj::gnss ALIAS cooptraj_gnss)
target_include_directories(cooptraj_gnss PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_gnss PUBLIC cooptraj::common cooptraj::geodesy)
cooptraj_set_warnings(cooptraj_gnss)
