# deploy/demo/make_report.py (the demo's HTML report, Python 3 standard library only): its unittest
# script builds tiny synthetic demo folders in a temporary directory and checks the report.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME demo_make_report
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_make_report.py
            ${PROJECT_SOURCE_DIR}/deploy/demo/make_report.py
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(demo_make_report PROPERTIES LABELS unit TIMEOUT 120)
else()
  message(STATUS "python3 not found: demo_make_report test not added")
endif()
