# The fusion engine: pipeline (sync + late fusion) -> tracker -> road model -> output rows. Pure.
add_library(cooptraj_engine src/row_builder.cpp)
add_library(cooptraj::engine ALIAS cooptraj_engine)
target_include_directories(cooptraj_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/fusion_server/lib/tracking/include)
target_link_libraries(cooptraj_engine PUBLIC cooptraj::common cooptraj::output)
cooptraj_set_warnings(cooptraj_engine)
