# systemd's service notification protocol for Type=notify units (libsystemd's sd_notify).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(cooptraj_service src/service_notify.cpp)
add_library(cooptraj::service ALIAS cooptraj_service)
target_include_directories(cooptraj_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_service PRIVATE PkgConfig::LIBSYSTEMD)
cooptraj_set_warnings(cooptraj_service)
