# fusion_server: pure libraries (lib/) and the daemon (app/).
# One module per folder under lib/ (each with its own CMakeLists.txt).
add_subdirectory(lib/output)
add_subdirectory(lib/tracking)
add_subdirectory(lib/metrics)
add_subdirectory(lib/pipeline)
add_subdirectory(lib/worldmodel)
add_subdirectory(lib/postprocess)
add_subdirectory(lib/engine)
add_library(cooptraj_fusion lib/src/agent_registry.cpp lib/src/detection_table.cpp)
add_library(cooptraj::fusion ALIAS cooptraj_fusion)
target_include_directories(cooptraj_fusion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib/include)
target_link_libraries(cooptraj_fusion PUBLIC cooptraj::common)
cooptraj_set_warnings(cooptraj_fusion)

add_executable(fusion_server app/main.cpp app/cmd_run.cpp app/fusion_server_app.cpp app/rotating_file.cpp
  app/cmd_track_kitti.cpp app/cmd_eval.cpp app/cmd_frenet.cpp app/cmd_postprocess.cpp app/cmd_postprocess_eval.cpp
  app/road_frame_loader.cpp app/tick_writer.cpp app/batch.cpp app/cmd_batch.cpp app/cmd_compare.cpp)
target_link_libraries(fusion_server PRIVATE cooptraj::fusion cooptraj::engine cooptraj::tracking cooptraj::metrics
  cooptraj::worldmodel cooptraj::postprocess cooptraj::app cooptraj::bag cooptraj::edge_agent_runtime
  nlohmann_json::nlohmann_json CLI11::CLI11)
cooptraj_set_warnings(fusion_server)
