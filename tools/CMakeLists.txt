# tools/: the offline programs, which may link anything; nothing deployed links tools/.
#   metrics - evaluation against ground truth: CLEAR MOT, HOTA, RMSE, the KITTI protocol,
#             the simulator's truth tables, detection accuracy (pure: parses from streams)
#   app     - cooptraj-tools: batch, compare, postprocess, postprocess-eval, eval, track-kitti,
#             frenet, detect-eval, report-data (fusion_server and edge_agent hand these subcommands over)
#   report  - the demo's HTML report: report-data's computation (C++) and make_report.py (draws)
#   soak    - cooptraj-soak: the fusion server under a fleet of scripted agents over DDS (./run bench, system_soak)
add_subdirectory(metrics)
add_subdirectory(report)

add_executable(cooptraj-tools app/main.cpp app/batch.cpp app/cmd_batch.cpp app/cmd_compare.cpp app/cmd_eval.cpp
  app/cmd_frenet.cpp app/cmd_postprocess.cpp app/cmd_postprocess_eval.cpp app/cmd_track_kitti.cpp
  app/road_frame_loader.cpp app/cmd_detect_eval.cpp app/kitti_bev.cpp app/cmd_map.cpp app/cmd_map_build.cpp
  app/cmd_map_eval.cpp app/cmd_export.cpp app/cmd_report_data.cpp app/turn_counts.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(cooptraj-tools PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_include_directories(cooptraj-tools SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cooptraj-tools PRIVATE cooptraj::server_runtime cooptraj::edge_agent_runtime cooptraj::metrics
  cooptraj::postprocess cooptraj::hdmap cooptraj::worldmodel cooptraj::map_file cooptraj::export cooptraj::tracking cooptraj::bag cooptraj::report_data
  nlohmann_json::nlohmann_json CLI11::CLI11 opencv_core opencv_imgproc opencv_imgcodecs)
cooptraj_set_warnings(cooptraj-tools)

find_package(PkgConfig REQUIRED)
pkg_check_modules(SOAK_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(cooptraj-soak soak/soak_main.cpp)
target_link_libraries(cooptraj-soak PRIVATE cooptraj::dds nlohmann_json::nlohmann_json CLI11::CLI11 PkgConfig::SOAK_HTTPLIB)
cooptraj_set_warnings(cooptraj-soak)
