# Camera driver: a video file written by the test, read back through the driver.
cooptraj_add_unit_test(test_camera SOURCES test_camera.cpp LIBS cooptraj::camera)
