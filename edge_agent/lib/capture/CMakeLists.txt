# Captured network traffic (pcap / pcapng through libpcap): the replay side of network sensors,
# and a classic-pcap writer (own code, no libpcap) for simulated traffic.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPCAP REQUIRED IMPORTED_TARGET libpcap)
add_library(cooptraj_capture src/pcap_reader.cpp src/pcap_writer.cpp)
add_library(cooptraj::capture ALIAS cooptraj_capture)
target_include_directories(cooptraj_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_capture PUBLIC cooptraj::common PRIVATE PkgConfig::LIBPCAP)
cooptraj_set_warnings(cooptraj_capture)
