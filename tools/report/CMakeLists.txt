# The demo's HTML report. report_data (C++) computes what the report shows (map layers, off-road
# rows, coverage and distances with eval's matching, the repair example with post-processing's
# predictions) as one JSON document; make_report.py (Python, matplotlib) only loads and draws.
add_library(cooptraj_report_data src/report_data.cpp)
add_library(cooptraj::report_data ALIAS cooptraj_report_data)
target_include_directories(cooptraj_report_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_report_data PUBLIC cooptraj::metrics cooptraj::worldmodel cooptraj::output
  nlohmann_json::nlohmann_json PRIVATE cooptraj::postprocess)
cooptraj_set_warnings(cooptraj_report_data)
