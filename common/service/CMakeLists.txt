# The daemons' service integration: systemd's notifications for Type=notify units (libsystemd's
# sd_notify), and the /healthz + /metrics HTTP endpoint (Debian's cpp-httplib) with Prometheus' text format.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(cooptraj_service src/service_notify.cpp src/metrics_text.cpp src/http_endpoint.cpp)
add_library(cooptraj::service ALIAS cooptraj_service)
target_include_directories(cooptraj_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_service PUBLIC cooptraj::common PRIVATE PkgConfig::LIBSYSTEMD PkgConfig::HTTPLIB Threads::Threads)
cooptraj_set_warnings(cooptraj_service)
