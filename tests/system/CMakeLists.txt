# System tests: start the real programs from build/bin and count what arrives.
cooptraj_add_test(test_vertical_slice LABEL system
  SOURCES test_vertical_slice.cpp
  LIBS cooptraj::dds nlohmann_json::nlohmann_json
  TIMEOUT 120)
target_include_directories(test_vertical_slice PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# The programs under test must be built first.
add_dependencies(test_vertical_slice edge_agent fusion_server)
