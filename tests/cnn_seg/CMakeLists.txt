# CNN segmentation tests: feature map channels against hand-computed values,
# cluster2d on hand-made network outputs, and the whole path (feature map ->
# OpenCV DNN -> clustering) on ONNX / Caffe models the tests build themselves
# (1x1 convolutions with chosen weights: ONNX written with Debian's ONNX
# protobuf classes, Caffe prototxt + hand-encoded caffemodel), since no
# trained weights can be shipped.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
cooptraj_add_unit_test(test_cnn_seg
  SOURCES test_feature_map.cpp test_cluster2d.cpp test_cnn_segmenter.cpp test_model.cpp
  LIBS cooptraj::cnn_seg onnx_proto protobuf::libprotobuf)
# The agent's detection stage with the cnn_seg backend (edge_agent/lib detection_stage.hpp).
cooptraj_add_unit_test(test_detection_stage SOURCES test_detection_stage.cpp LIBS cooptraj::edge)
