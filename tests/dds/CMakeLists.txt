# Real DDS over loopback (tests/dds/profiles), each test on its own domain id.
cooptraj_add_integration_test(test_dds_interop
  SOURCES test_dds_interop.cpp
  LIBS cooptraj::dds
  TIMEOUT 60)
target_include_directories(test_dds_interop PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

cooptraj_add_integration_test(test_dds_profiles
  SOURCES test_dds_profiles.cpp
  LIBS cooptraj::dds cooptraj::config fastrtps fastcdr
  TIMEOUT 60)
target_include_directories(test_dds_profiles PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The offline CDR codec (no participant): encode / decode of every message type.
cooptraj_add_unit_test(test_dds_cdr
  SOURCES test_dds_cdr.cpp
  LIBS cooptraj::dds
  TIMEOUT 30)
target_include_directories(test_dds_cdr PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The subscriber queue: drop-oldest and wait-for-room (keep-all recording).
cooptraj_add_unit_test(test_bounded_queue
  SOURCES test_bounded_queue.cpp
  LIBS cooptraj::dds
  TIMEOUT 30)

# The ROS 2 message package (idl/ros2/cooptraj_msgs) against the IDL: fields, and the CDR read back by the .msg files.
cooptraj_add_unit_test(test_ros2_msgs
  SOURCES test_ros2_msgs.cpp
  LIBS cooptraj::dds
  TIMEOUT 30)
target_include_directories(test_ros2_msgs PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_ros2_msgs PRIVATE COOPTRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# ROS 2 naming on the wire, both vendors.
cooptraj_add_integration_test(test_ros2_naming
  SOURCES test_ros2_naming.cpp
  LIBS cooptraj::dds
  TIMEOUT 60)
target_include_directories(test_ros2_naming PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# Reliable 70 kB samples at 30 Hz, every writer/reader vendor pair.
cooptraj_add_integration_test(test_dds_large_samples
  SOURCES test_dds_large_samples.cpp
  LIBS cooptraj::dds
  TIMEOUT 120)
target_include_directories(test_dds_large_samples PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# DDS Security on both vendors (a PKI made by deploy/security/make-pki.sh at
# test time; the capture test needs CAP_NET_RAW for an AF_PACKET socket on lo).
# The agents, intruders and observers run as dds_security_peer processes.
add_executable(dds_security_peer dds_security_peer.cpp)
target_link_libraries(dds_security_peer PRIVATE cooptraj::dds)
target_include_directories(dds_security_peer PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(dds_security_peer PRIVATE COOPTRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cooptraj_set_warnings(dds_security_peer)

cooptraj_add_integration_test(test_dds_security
  SOURCES test_dds_security.cpp
  LIBS cooptraj::dds
  TIMEOUT 90)
target_include_directories(test_dds_security PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_dds_security PRIVATE DDS_SECURITY_PEER="$<TARGET_FILE:dds_security_peer>")
add_dependencies(test_dds_security dds_security_peer)

# Fuzzer: bytes -> a CDR sample of any message type -> dds::decode_cdr (the
# generated Fast DDS PubSubTypes and Fast CDR, as a reader deserialises a
# sample off the network), with round trips of what decodes. The seeds are the
# sample messages' encodings, written at build time by cdr_fuzz_seeds so that
# they follow the IDL.
if(COOPTRAJ_CLANGXX AND NOT COOPTRAJ_SANITIZE)
  set(_cdr_seeds ${CMAKE_BINARY_DIR}/fuzz_seed_files/cdr_samples)
  file(MAKE_DIRECTORY ${_cdr_seeds})
  add_executable(cdr_fuzz_seeds cdr_fuzz_seeds.cpp)
  target_link_libraries(cdr_fuzz_seeds PRIVATE cooptraj::dds)
  target_include_directories(cdr_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  cooptraj_set_warnings(cdr_fuzz_seeds)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/cdr_fuzz_seeds.stamp
    COMMAND cdr_fuzz_seeds ${_cdr_seeds}
    COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/cdr_fuzz_seeds.stamp
    DEPENDS cdr_fuzz_seeds
    COMMENT "fuzz_cdr seeds"
    VERBATIM)
  set(_dds ${PROJECT_SOURCE_DIR}/common/dds)
  set(_idl ${CMAKE_BINARY_DIR}/idl/fastdds)
  cooptraj_add_fuzzer(fuzz_cdr
    SOURCES fuzz_cdr.cpp ${_dds}/src/fastdds_backend.cpp ${_dds}/src/dds_types.cpp
            ${_idl}/cooptraj_msgs.cxx ${_idl}/cooptraj_msgsPubSubTypes.cxx
            ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp ${PROJECT_SOURCE_DIR}/common/core/src/clock.cpp
            ${PROJECT_SOURCE_DIR}/common/log/src/logging.cpp
    INCLUDES ${_dds}/include ${_idl} ${PROJECT_SOURCE_DIR}/common/log/include
    FLAGS -DSPDLOG_SHARED_LIB -DSPDLOG_COMPILED_LIB -DSPDLOG_FMT_EXTERNAL
    LIBS -lfastrtps -lfastcdr -lspdlog -lfmt
    SEEDS ${_cdr_seeds}
    DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/cdr_fuzz_seeds.stamp cooptraj_idl_fastdds
    MAX_LEN 4096
    SECONDS 5)
endif()
