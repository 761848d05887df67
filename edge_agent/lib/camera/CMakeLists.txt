# cooptraj_camera: USB / V4L2 cameras and video files through OpenCV, JPEG
# frames for publishing, recording with a timestamp sidecar. The stamping
# policy and the sidecar format (stamping.cpp) are pure.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(cooptraj_camera src/stamping.cpp src/camera.cpp src/camera_config.cpp)
add_library(cooptraj::camera ALIAS cooptraj_camera)
target_include_directories(cooptraj_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(cooptraj_camera SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cooptraj_camera PUBLIC cooptraj::common cooptraj::config ${OpenCV_LIBS})
cooptraj_set_warnings(cooptraj_camera)
