# cooptraj::cnn_seg — Apollo-style CNN segmentation of LiDAR clouds: the
# 8-channel bird's-eye feature map, OpenCV DNN inference (CPU) on a model the
# user brings (ONNX or Caffe), and Apollo's cluster2d cell clustering. Pure
# except model_file.cpp, the one seam that reads the model files into memory.
find_package(OpenCV REQUIRED COMPONENTS core dnn)
add_library(cooptraj_cnn_seg
  src/feature_map.cpp
  src/cnn_model.cpp
  src/model_file.cpp
  src/cluster2d.cpp
  src/cnn_segmenter.cpp)
add_library(cooptraj::cnn_seg ALIAS cooptraj_cnn_seg)
target_include_directories(cooptraj_cnn_seg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(cooptraj_cnn_seg SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cooptraj_cnn_seg PUBLIC cooptraj::common cooptraj::config cooptraj::lidar PRIVATE opencv_core opencv_dnn)
cooptraj_set_warnings(cooptraj_cnn_seg)
