# Tests of the tracker module (fusion_server/lib/tracking).
cooptraj_add_unit_test(test_tracking
  SOURCES test_motion_model.cpp test_tracker.cpp test_kitti.cpp
  LIBS cooptraj::tracking cooptraj::config)
