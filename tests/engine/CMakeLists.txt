cooptraj_add_unit_test(test_row_builder SOURCES test_row_builder.cpp LIBS cooptraj::engine)
cooptraj_add_unit_test(test_world_model_road SOURCES test_world_model_road.cpp LIBS cooptraj::engine cooptraj::sim)
cooptraj_add_unit_test(test_road_frame_loader
  SOURCES test_road_frame_loader.cpp ${PROJECT_SOURCE_DIR}/tools/app/road_frame_loader.cpp
  LIBS cooptraj::worldmodel cooptraj::map_file cooptraj::postprocess cooptraj::geodesy cooptraj::sim)
target_include_directories(test_road_frame_loader PRIVATE ${PROJECT_SOURCE_DIR}/tools/app)
cooptraj_add_unit_test(test_tick_schedule SOURCES test_tick_schedule.cpp LIBS cooptraj::engine)
