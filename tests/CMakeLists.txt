find_package(GTest REQUIRED)
include(GoogleTest)

# Directory of the shared public test data (../shared/data beside the repository).
set(COOPTRAJ_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data CACHE PATH "Shared public test data")

# cooptraj_add_test(<name> LABEL <unit|integration|system> SOURCES ... LIBS ... [TIMEOUT s])
function(cooptraj_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    COOPTRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    COOPTRAJ_BINARY_DIR="${PROJECT_BINARY_DIR}"
    COOPTRAJ_SHARED_DATA_DIR="${COOPTRAJ_SHARED_DATA_DIR}")
  cooptraj_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 30
    NO_PRETTY_VALUES)
endfunction()

function(cooptraj_add_unit_test name)
  cooptraj_add_test(${name} LABEL unit ${ARGN})
endfunction()

function(cooptraj_add_integration_test name)
  cooptraj_add_test(${name} LABEL integration ${ARGN})
endfunction()

add_subdirectory(unit)
add_subdirectory(dds)
add_subdirectory(system)
add_subdirectory(engine)
add_subdirectory(capture)
add_subdirectory(tracking)
add_subdirectory(metrics)
add_subdirectory(pipeline)
add_subdirectory(worldmodel)
add_subdirectory(postprocess)
add_subdirectory(hdmap)
add_subdirectory(export)
add_subdirectory(viz)
add_subdirectory(lidar)
add_subdirectory(ros1)
add_subdirectory(gnss)
add_subdirectory(can)
add_subdirectory(camera)
add_subdirectory(detection)
add_subdirectory(sim)
add_subdirectory(cnn_seg)
add_subdirectory(bag)
add_subdirectory(demo)
add_subdirectory(sensor_bag)
add_subdirectory(layout)
add_subdirectory(sweep)
add_subdirectory(fuzz)
