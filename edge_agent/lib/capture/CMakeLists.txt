# Captured network traffic (pcap / pcapng, own record reader that reads on past damaged records):
# the replay side of network sensors, and a classic-pcap writer for simulated traffic.
add_library(cooptraj_capture src/pcap_reader.cpp src/pcap_writer.cpp)
add_library(cooptraj::capture ALIAS cooptraj_capture)
target_include_directories(cooptraj_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_capture PUBLIC cooptraj::common PRIVATE cooptraj::log)
cooptraj_set_warnings(cooptraj_capture)
