cooptraj_add_unit_test(test_geometry SOURCES test_geometry.cpp test_angles.cpp test_csv.cpp LIBS cooptraj::common)
cooptraj_add_unit_test(test_assignment SOURCES test_assignment.cpp test_min_cost_assignment.cpp LIBS cooptraj::common)
cooptraj_add_unit_test(test_oriented_box SOURCES test_oriented_box.cpp LIBS cooptraj::common)
cooptraj_add_unit_test(test_geodesy SOURCES test_geodesy.cpp LIBS cooptraj::geodesy)
cooptraj_add_unit_test(test_config SOURCES test_config.cpp LIBS cooptraj::config)
cooptraj_add_unit_test(test_logging SOURCES test_logging.cpp LIBS cooptraj::log)
cooptraj_add_unit_test(test_oriented_box_vs_boost SOURCES test_oriented_box_vs_boost.cpp LIBS cooptraj::common)
cooptraj_add_unit_test(test_scripted_drive SOURCES test_scripted_drive.cpp LIBS cooptraj::edge)
cooptraj_add_unit_test(test_frame_builder SOURCES test_frame_builder.cpp LIBS cooptraj::edge)
cooptraj_add_unit_test(test_pose_buffer SOURCES test_pose_buffer.cpp LIBS cooptraj::edge)
cooptraj_add_unit_test(test_gnss_clock_offset SOURCES test_gnss_clock_offset.cpp LIBS cooptraj::edge)
cooptraj_add_unit_test(test_number_check SOURCES test_number_check.cpp LIBS cooptraj::app CLI11::CLI11)
cooptraj_add_unit_test(test_sensor_config SOURCES test_sensor_config.cpp LIBS cooptraj::edge)
cooptraj_add_unit_test(test_agent_registry SOURCES test_agent_registry.cpp LIBS cooptraj::fusion)
cooptraj_add_unit_test(test_detection_table SOURCES test_detection_table.cpp LIBS cooptraj::fusion)
cooptraj_add_unit_test(test_app_config SOURCES test_app_config.cpp LIBS cooptraj::edge_agent_runtime CLI11::CLI11)
target_include_directories(test_app_config PRIVATE ${PROJECT_SOURCE_DIR}/edge_agent/app)
cooptraj_add_unit_test(test_replay_timeline SOURCES test_replay_timeline.cpp LIBS cooptraj::edge_agent_runtime)
cooptraj_add_unit_test(test_output_table SOURCES test_output_table.cpp LIBS cooptraj::output)
cooptraj_add_unit_test(test_deploy_configs SOURCES test_deploy_configs.cpp
  LIBS cooptraj::server_runtime cooptraj::edge_agent_runtime cooptraj::hdmap)
cooptraj_add_unit_test(test_world_map SOURCES test_world_map.cpp LIBS cooptraj::server_runtime)

# The daemons' service integration (common/service): Prometheus text, the /healthz + /metrics
# endpoint on loopback, the systemd notifier outside systemd.
cooptraj_add_unit_test(test_service
  SOURCES test_service.cpp
  LIBS cooptraj::service)
cooptraj_add_unit_test(test_server_metrics
  SOURCES test_server_metrics.cpp
  LIBS cooptraj::server_runtime)
target_include_directories(test_server_metrics PRIVATE ${PROJECT_SOURCE_DIR}/fusion_server/app)
cooptraj_add_unit_test(test_agent_metrics
  SOURCES test_agent_metrics.cpp
  LIBS cooptraj::edge_agent_runtime)

# Fuzzer: bytes -> the paper's output table reader (CSV and JSON lines), with
# CSV and JSON lines round trips of what it accepts.
cooptraj_add_fuzzer(fuzz_output_table
  SOURCES fuzz_output_table.cpp ${PROJECT_SOURCE_DIR}/fusion_server/lib/output/src/output_table.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/csv.cpp ${PROJECT_SOURCE_DIR}/common/core/src/messages.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/fusion_server/lib/output/include
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/output_table
  MAX_LEN 4096
  SECONDS 5)

# Fuzzer: bytes -> the YAML config loader (overrides, every binding kind, the
# key audit) into a struct of every kind, the detector and postprocess configs
# and the message bindings; seeded with the shipped configs.
cooptraj_add_fuzzer(fuzz_config
  SOURCES fuzz_config.cpp ${PROJECT_SOURCE_DIR}/common/config/src/config.cpp
          ${PROJECT_SOURCE_DIR}/common/config/src/message_binds.cpp
          ${PROJECT_SOURCE_DIR}/edge_agent/lib/detection/src/config.cpp
          ${PROJECT_SOURCE_DIR}/fusion_server/lib/postprocess/src/config.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp ${PROJECT_SOURCE_DIR}/common/core/src/messages.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/common/config/include ${PROJECT_SOURCE_DIR}/edge_agent/lib/detection/include
           ${PROJECT_SOURCE_DIR}/fusion_server/lib/postprocess/include ${PROJECT_SOURCE_DIR}/edge_agent/lib/lidar/include
           /usr/include/eigen3
  LIBS -lyaml-cpp
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/config ${PROJECT_SOURCE_DIR}/deploy/config
  MAX_LEN 2048
  SECONDS 5)
