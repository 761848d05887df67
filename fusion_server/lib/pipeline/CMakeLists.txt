# The fusion server's pure "frames in, fused detections out" pipeline:
# time synchronisation by LiDAR capture time, projection into the map frame,
# motion compensation to the fusion instant and late fusion (spatially indexed).
add_library(cooptraj_pipeline
  src/clock_offset.cpp
  src/sync.cpp
  src/projection.cpp
  src/late_fusion.cpp
  src/pipeline.cpp
  src/config_bind.cpp)
add_library(cooptraj::pipeline ALIAS cooptraj_pipeline)
target_include_directories(cooptraj_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# tracking: the contract types it hands the tracker (cooptraj/tracking/types.hpp: Detection, DetectionBatch).
target_link_libraries(cooptraj_pipeline PUBLIC cooptraj::common cooptraj::config cooptraj::tracking)
cooptraj_set_warnings(cooptraj_pipeline)
