cooptraj_add_unit_test(test_row_builder SOURCES test_row_builder.cpp LIBS cooptraj::engine)
