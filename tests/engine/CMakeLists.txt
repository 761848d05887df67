cooptraj_add_unit_test(test_row_builder SOURCES test_row_builder.cpp LIBS cooptraj::engine)
cooptraj_add_unit_test(test_world_model_road SOURCES test_world_model_road.cpp LIBS cooptraj::engine)
