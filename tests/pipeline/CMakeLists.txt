# Unit tests of the fusion pipeline (fusion_server/lib/pipeline).
cooptraj_add_unit_test(test_pipeline_sync SOURCES test_sync.cpp LIBS cooptraj::pipeline)
cooptraj_add_unit_test(test_pipeline_projection SOURCES test_projection.cpp LIBS cooptraj::pipeline)
cooptraj_add_unit_test(test_pipeline_late_fusion SOURCES test_late_fusion.cpp LIBS cooptraj::pipeline)
cooptraj_add_unit_test(test_pipeline_end_to_end SOURCES test_pipeline.cpp LIBS cooptraj::pipeline)
# The parallel-equals-sequential test uses the app layer's header-only thread pool.
target_include_directories(test_pipeline_end_to_end PRIVATE ${PROJECT_SOURCE_DIR}/common/app/include)
