# The fusion engine: pipeline (sync + late fusion) -> tracker -> road model -> output rows. Pure.
add_library(cooptraj_engine src/row_builder.cpp src/fusion_engine.cpp src/world_model_road.cpp src/tick_schedule.cpp)
add_library(cooptraj::engine ALIAS cooptraj_engine)
target_include_directories(cooptraj_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_engine PUBLIC cooptraj::common cooptraj::output cooptraj::geodesy cooptraj::pipeline
  cooptraj::tracking cooptraj::worldmodel PRIVATE cooptraj::config)
cooptraj_set_warnings(cooptraj_engine)
