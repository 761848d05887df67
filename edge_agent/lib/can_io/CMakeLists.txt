# cooptraj_can_io: CAN adapters behind the CanBus seam: SocketCAN raw sockets
# (Linux), cannelloni over UDP, candump log replay and an in-memory bus.
add_library(cooptraj_can_io src/socketcan_bus.cpp src/udp_can_bus.cpp src/log_bus.cpp)
add_library(cooptraj::can_io ALIAS cooptraj_can_io)
target_include_directories(cooptraj_can_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_can_io PUBLIC cooptraj::can cooptraj::common cooptraj::log)
cooptraj_set_warnings(cooptraj_can_io)
