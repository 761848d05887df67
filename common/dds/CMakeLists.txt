# DDS adapter: one public interface, two backends. Each backend compiles in its
# own target so the two generated cooptraj_msgs.h headers never meet.

# Vendor-neutral part (names, QoS table), used by both backends.
add_library(cooptraj_dds_types STATIC src/dds_types.cpp)
target_include_directories(cooptraj_dds_types PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_dds_types PUBLIC cooptraj::common Threads::Threads)
cooptraj_set_warnings(cooptraj_dds_types)

add_library(cooptraj_dds_fastdds STATIC src/fastdds_backend.cpp)
target_link_libraries(cooptraj_dds_fastdds PUBLIC cooptraj_dds_types PRIVATE cooptraj_idl_fastdds cooptraj::log)
cooptraj_set_warnings(cooptraj_dds_fastdds)

add_library(cooptraj_dds_cyclone STATIC src/cyclone_backend.cpp)
target_link_libraries(cooptraj_dds_cyclone PUBLIC cooptraj_dds_types PRIVATE cooptraj_idl_cyclone cooptraj::log)
# Cyclone DDS's DDS Security plugins (libdds_security_{auth,ac,crypto}.so): Debian
# installs them in a folder of their own, off the loader's search path.
find_path(COOPTRAJ_CYCLONE_SECURITY_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/local/lib
  DOC "Folder of Cyclone DDS's security plugin libraries")
if(NOT COOPTRAJ_CYCLONE_SECURITY_DIR)
  message(WARNING "Cyclone DDS security plugins (libdds_security_auth.so) not found: dds.security on Cyclone DDS will fail")
  set(COOPTRAJ_CYCLONE_SECURITY_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian)
endif()
target_compile_definitions(cooptraj_dds_cyclone PRIVATE COOPTRAJ_CYCLONE_SECURITY_DIR="${COOPTRAJ_CYCLONE_SECURITY_DIR}")
cooptraj_set_warnings(cooptraj_dds_cyclone)
# Cyclone's C headers use C idioms our C++ warning set rejects.
target_compile_options(cooptraj_dds_cyclone PRIVATE -Wno-old-style-cast -Wno-pedantic -Wno-missing-field-initializers)

add_library(cooptraj_dds src/participant.cpp)
add_library(cooptraj::dds ALIAS cooptraj_dds)
target_link_libraries(cooptraj_dds PUBLIC cooptraj_dds_types PRIVATE cooptraj_dds_fastdds cooptraj_dds_cyclone)
cooptraj_set_warnings(cooptraj_dds)
