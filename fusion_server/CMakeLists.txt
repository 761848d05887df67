# fusion_server: pure libraries (lib/) and the daemon (app/).
# One module per folder under lib/ (each with its own CMakeLists.txt).
add_subdirectory(lib/output)
add_subdirectory(lib/engine)
# Modules being built up join when present (COOPTRAJ_SKIP_MODULES lists ones to leave out).
set(COOPTRAJ_SKIP_MODULES "" CACHE STRING "fusion_server modules to leave out of the build")
foreach(module tracking metrics worldmodel postprocess pipeline)
  if(module IN_LIST COOPTRAJ_SKIP_MODULES)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib/${module}/CMakeLists.txt)
    add_subdirectory(lib/${module})
  endif()
endforeach()

add_library(cooptraj_fusion lib/src/agent_registry.cpp lib/src/detection_table.cpp)
add_library(cooptraj::fusion ALIAS cooptraj_fusion)
target_include_directories(cooptraj_fusion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib/include)
target_link_libraries(cooptraj_fusion PUBLIC cooptraj::common)
cooptraj_set_warnings(cooptraj_fusion)

add_executable(fusion_server app/main.cpp app/cmd_run.cpp app/fusion_server_app.cpp)
target_link_libraries(fusion_server PRIVATE cooptraj::fusion cooptraj::app nlohmann_json::nlohmann_json CLI11::CLI11)
cooptraj_set_warnings(fusion_server)
