# The paper's output table: row type, CSV / JSON-lines writing, CSV reading.
add_library(cooptraj_output src/output_table.cpp)
add_library(cooptraj::output ALIAS cooptraj_output)
target_include_directories(cooptraj_output PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_output PUBLIC cooptraj::common PRIVATE nlohmann_json::nlohmann_json)
cooptraj_set_warnings(cooptraj_output)
