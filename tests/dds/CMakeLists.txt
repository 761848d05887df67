# Real DDS over loopback (tests/dds/profiles), each test on its own domain id.
cooptraj_add_integration_test(test_dds_interop
  SOURCES test_dds_interop.cpp
  LIBS cooptraj::dds
  TIMEOUT 60)
target_include_directories(test_dds_interop PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

cooptraj_add_integration_test(test_dds_profiles
  SOURCES test_dds_profiles.cpp
  LIBS cooptraj::dds fastrtps fastcdr
  TIMEOUT 60)
target_include_directories(test_dds_profiles PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
