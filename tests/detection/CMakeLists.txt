# Detection tests: hull / calipers on known polygons, box fitting on ray-cast
# synthetic clusters, ground segmentation (slopes, crowns, curbs), clustering,
# bad input and configuration; real-data sanity checks (KITTI, Autoware PCD).
cooptraj_add_unit_test(test_detection
  SOURCES test_hull_calipers.cpp test_box_fitting.cpp test_ground_clustering.cpp test_detector.cpp
          test_side_by_side.cpp
  LIBS cooptraj::detection)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
cooptraj_add_integration_test(test_detection_real_data
  SOURCES test_real_data.cpp
  LIBS cooptraj::detection cooptraj::lidar_io cooptraj::metrics cooptraj::tracking ${OpenCV_LIBS} Eigen3::Eigen)
target_include_directories(test_detection_real_data SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The `detect` subcommand built into a harness of its own (see detect_main.cpp).
add_executable(detect_harness detect_main.cpp ${PROJECT_SOURCE_DIR}/edge_agent/app/cmd_detect.cpp)
target_include_directories(detect_harness PRIVATE ${PROJECT_SOURCE_DIR}/edge_agent/app)
target_link_libraries(detect_harness PRIVATE cooptraj::edge cooptraj::detection cooptraj::lidar_io cooptraj::log cooptraj::app
  CLI11::CLI11)
cooptraj_set_warnings(detect_harness)
cooptraj_add_integration_test(test_detect_cli SOURCES test_detect_cli.cpp LIBS cooptraj::lidar_io)
target_compile_definitions(test_detect_cli PRIVATE DETECT_BIN="$<TARGET_FILE:detect_harness>")
add_dependencies(test_detect_cli detect_harness)
