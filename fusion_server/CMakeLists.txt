# fusion_server: pure libraries (lib/) and the daemon (app/).
# One module per folder under lib/ (each with its own CMakeLists.txt).
add_subdirectory(lib/output)
add_subdirectory(lib/tracking)
add_subdirectory(lib/pipeline)
add_subdirectory(lib/postprocess)
add_subdirectory(lib/hdmap)
add_subdirectory(lib/export)
add_subdirectory(lib/engine)
add_library(cooptraj_fusion lib/src/agent_registry.cpp lib/src/detection_table.cpp)
add_library(cooptraj::fusion ALIAS cooptraj_fusion)
target_include_directories(cooptraj_fusion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib/include)
target_link_libraries(cooptraj_fusion PUBLIC cooptraj::common)
cooptraj_set_warnings(cooptraj_fusion)

# The daemon itself (configuration, DDS in, engine, tables out) as a library: the
# fusion_server program runs it live, cooptraj-tools' batch mode runs it offline.
# The live view's WebSocket server, a C++17 unit of its own: websocketpp 0.8 does not compile as C++20.
find_package(websocketpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
add_library(cooptraj_viz STATIC app/viz_server.cpp)
set_target_properties(cooptraj_viz PROPERTIES CXX_STANDARD 17)
target_include_directories(cooptraj_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(cooptraj_viz PRIVATE websocketpp::websocketpp Boost::headers nlohmann_json::nlohmann_json
  Threads::Threads)
cooptraj_set_warnings(cooptraj_viz)

add_library(cooptraj_server_runtime STATIC app/fusion_server_app.cpp app/rotating_file.cpp app/tick_writer.cpp
  app/viz_scene.cpp app/server_metrics.cpp)
add_library(cooptraj::server_runtime ALIAS cooptraj_server_runtime)
target_include_directories(cooptraj_server_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(cooptraj_server_runtime PUBLIC cooptraj::fusion cooptraj::engine cooptraj::tracking
  cooptraj::worldmodel cooptraj::app cooptraj_viz cooptraj::service PRIVATE cooptraj::map_file nlohmann_json::nlohmann_json)
cooptraj_set_warnings(cooptraj_server_runtime)

# The deployed daemon: `run` only; the offline subcommands are handed over to
# cooptraj-tools (tools/), so this links no PCL, OpenCV, ROS 1 or simulator.
add_executable(fusion_server app/main.cpp app/cmd_run.cpp)
target_link_libraries(fusion_server PRIVATE cooptraj::server_runtime cooptraj::app CLI11::CLI11)
cooptraj_set_warnings(fusion_server)
