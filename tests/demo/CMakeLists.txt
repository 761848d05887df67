# tools/report/make_report.py (the demo's HTML report; matplotlib and PyYAML, Debian's python3-matplotlib and
# python3-yaml): its unittest script builds tiny synthetic demo folders, report_data.json included, in a
# temporary directory and checks the report. The script runs the report with an interpreter that has both
# packages ($REPORT_PYTHON, this one, else /usr/bin/python3).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME demo_make_report
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_make_report.py
            ${PROJECT_SOURCE_DIR}/tools/report/make_report.py
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(demo_make_report PROPERTIES LABELS unit TIMEOUT 120)
else()
  message(STATUS "python3 not found: demo_make_report test not added")
endif()

# report-data (C++): the report's computed data on a small drive built in memory.
cooptraj_add_unit_test(test_report_data
  SOURCES test_report_data.cpp
  LIBS cooptraj::report_data cooptraj::postprocess cooptraj::metrics cooptraj::worldmodel)
