# Fusion pipeline benchmarks (fusion_server/lib/pipeline): one fusion tick of
# 100 agents x 50 boxes (sync + projection + motion + late fusion), with the
# spatial index and against the all-pairs IoU baseline.
if(TARGET cooptraj_pipeline)
  cooptraj_add_benchmark(bench_pipeline
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_pipeline.cpp
    LIBS cooptraj::pipeline)
endif()
if(TARGET bench_pipeline)
  # The app layer's header-only thread pool for the 2-thread case.
  target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/common/app/include)
endif()
