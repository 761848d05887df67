# The dependency rules of the tree (docs/ARCHITECTURE.md, tools/layout/check_layout.py):
#   layout_dependency_rules      every #include and every CMake target of this tree obeys them
#   layout_checker               the checker fails on planted violations (includes and targets)
#   layout_daemon_libraries      the deployed fusion_server links no PCL, OpenCV or ROS 1 library (ldd)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layout_dependency_rules
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/layout/check_layout.py
          --source ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
add_test(NAME layout_checker
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_layout.py ${PROJECT_SOURCE_DIR})
add_test(NAME layout_daemon_libraries
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_daemon_libraries.sh $<TARGET_FILE:fusion_server>)
set_tests_properties(layout_dependency_rules layout_checker layout_daemon_libraries PROPERTIES LABELS unit TIMEOUT 120)
