# cooptraj_bench_record: sustained DDS recording rate and loss through the
# real `cooptraj-bag record` (keep-all next to keep-last in one run, both
# vendors, small and 16 KiB samples); run by run-benchmarks.sh, which merges
# its records into the summary. Not a Google Benchmark program: it times a
# whole recorder process. See bench_record_dds.cpp.
if(TARGET cooptraj::bag AND TARGET cooptraj::dds)
  add_executable(cooptraj_bench_record ${CMAKE_CURRENT_LIST_DIR}/bench_record_dds.cpp)
  target_link_libraries(cooptraj_bench_record PRIVATE cooptraj::bag cooptraj::dds CLI11::CLI11)
  # testing::Process and testing::wait_until (tests/support) are header-only.
  target_include_directories(cooptraj_bench_record PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(cooptraj_bench_record PRIVATE COOPTRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(cooptraj_bench_record cooptraj-bag)
  cooptraj_set_warnings(cooptraj_bench_record)
endif()
