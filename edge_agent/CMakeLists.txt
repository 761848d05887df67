# edge_agent: pure libraries and adapters (lib/<module>/) and the program (app/).
add_subdirectory(lib/capture)

add_library(cooptraj_edge lib/src/scripted_drive.cpp lib/src/frame_builder.cpp)
add_library(cooptraj::edge ALIAS cooptraj_edge)
target_include_directories(cooptraj_edge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib/include)
target_link_libraries(cooptraj_edge PUBLIC cooptraj::common cooptraj::geodesy)
cooptraj_set_warnings(cooptraj_edge)

add_executable(edge_agent app/main.cpp app/cmd_run.cpp app/edge_agent_app.cpp)
target_link_libraries(edge_agent PRIVATE cooptraj::edge cooptraj::app CLI11::CLI11)
cooptraj_set_warnings(edge_agent)
