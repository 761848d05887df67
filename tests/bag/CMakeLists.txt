# cooptraj-bag: storage and format in a temp dir, and real record/play
# processes over loopback DDS (domain ids test_domain_id(60..69)).
cooptraj_add_unit_test(test_bag_format
  SOURCES test_bag_format.cpp
  LIBS cooptraj::bag
  TIMEOUT 30)

cooptraj_add_unit_test(test_bag_storage
  SOURCES test_bag_storage.cpp
  LIBS cooptraj::bag
  TIMEOUT 60)
target_compile_definitions(test_bag_storage PRIVATE COOPTRAJ_BAG_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

cooptraj_add_integration_test(test_bag_record_play
  SOURCES test_bag_record_play.cpp
  LIBS cooptraj::bag cooptraj::dds
  TIMEOUT 120)
target_include_directories(test_bag_record_play PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_bag_record_play cooptraj-bag)

# Fuzzer: bytes -> a rosbag2 .db3 (sqlite3, not instrumented) -> BagReader, a
# cursor over every message, the summary; seeded with a small two-topic file.
set(_bag ${PROJECT_SOURCE_DIR}/common/bag)
cooptraj_add_fuzzer(fuzz_rosbag2
  SOURCES fuzz_rosbag2.cpp ${_bag}/src/storage.cpp ${_bag}/src/format.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${_bag}/include
  LIBS -lsqlite3 -lyaml-cpp
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/rosbag2
  MAX_LEN 8192
  SECONDS 5)
