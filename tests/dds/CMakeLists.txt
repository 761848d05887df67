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
