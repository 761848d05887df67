# The validation sweep's summary (tools/sweep/summarize_sweep.py) on hand-made eval JSON.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME sweep_summary
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_summarize_sweep.py ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_summary PROPERTIES LABELS unit TIMEOUT 60)
