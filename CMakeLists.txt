cmake_minimum_required(VERSION 3.25)
project(CoopTraj VERSION 0.1.0 LANGUAGES C CXX)

# Release with debug info unless the user asks for something else.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Every program lands in build/bin, every library in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(COOPTRAJ_BUILD_TESTS "Build the test suite" ON)
option(COOPTRAJ_BUILD_BENCHMARKS "Build the benchmarks" ON)
# Sanitizer build: a comma list for -fsanitize= (address,undefined or thread),
# set by `./run build|test --sanitize LIST` in its own build folder.
set(COOPTRAJ_SANITIZE "" CACHE STRING "Sanitizers for -fsanitize= (empty: none)")

# Ask for CMake's file API codemodel: tools/layout/check_layout.py reads every
# target's dependencies from it (the layout_dependency_rules test). CMake answers
# the queries that exist when it starts: `./run` writes this one before the first
# configure; a build tree configured by hand has it from its second cmake run.
file(WRITE ${CMAKE_BINARY_DIR}/.cmake/api/v1/query/client-cooptraj/codemodel-v2 "")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake /usr/share/cmake/geographiclib)
include(CoopTrajWarnings)
include(CoopTrajSanitize)
include(CoopTrajIdl)
include(CoopTrajFuzz)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(edge_agent)
add_subdirectory(fusion_server)
add_subdirectory(sim)
add_subdirectory(tools)

# Install rules and the Debian packages (cpack -G DEB): deploy/packaging.cmake.
include(deploy/packaging.cmake)

if(COOPTRAJ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COOPTRAJ_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
