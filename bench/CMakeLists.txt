# bench/: Google Benchmark programs (build/bin/bench_*) and the tool that
# turns their JSON output into build/bench/summary.json (run-benchmarks.sh).
#
# Naming contract (read by cooptraj_bench_summary): a case `X` measured
# against a reference implementation has a sibling `X__baseline_<name>` in the
# same program, so both run side by side in one process and one run.
find_package(benchmark REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Geometry: the IoU baseline

# cooptraj_add_benchmark(<name> SOURCES ... LIBS ...)
function(cooptraj_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
  cooptraj_set_warnings(${name})
endfunction()

cooptraj_add_benchmark(bench_geometry
  SOURCES bench_geometry.cpp
  LIBS cooptraj::common cooptraj::geodesy Boost::headers)

add_executable(cooptraj_bench_summary bench_summary.cpp)
target_link_libraries(cooptraj_bench_summary PRIVATE cooptraj::common nlohmann_json::nlohmann_json)
cooptraj_set_warnings(cooptraj_bench_summary)

# Benchmarks of other modules register themselves in bench/<module>.cmake.
file(GLOB COOPTRAJ_BENCH_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(module_file ${COOPTRAJ_BENCH_MODULES})
  include(${module_file})
endforeach()
