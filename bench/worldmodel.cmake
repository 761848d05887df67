# World model benchmarks (bench/bench_worldmodel.cpp).
if(TARGET cooptraj::worldmodel)
  cooptraj_add_benchmark(bench_worldmodel
    SOURCES bench_worldmodel.cpp
    LIBS cooptraj::worldmodel cooptraj::sim)
  if(DEFINED COOPTRAJ_SHARED_DATA_DIR)
    set(_wm_shared ${COOPTRAJ_SHARED_DATA_DIR})
  else()
    set(_wm_shared ${PROJECT_SOURCE_DIR}/../shared/data)
  endif()
  target_compile_definitions(bench_worldmodel PRIVATE COOPTRAJ_SHARED_DATA_DIR="${_wm_shared}")
  target_include_directories(bench_worldmodel PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
