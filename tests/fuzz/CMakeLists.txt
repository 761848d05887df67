# ./run fuzz's runner (tools/fuzz/run_fuzz.py) on stand-in fuzzers: table, summary.json, failure kinds.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME fuzz_runner
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_run_fuzz.py ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz_runner PROPERTIES LABELS unit TIMEOUT 60)
