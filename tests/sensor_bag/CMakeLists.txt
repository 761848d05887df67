# cooptraj::sensor_bag: CDR of the raw message types (pure, in memory) and
# recorder -> bag -> replay sources in temporary directories under /tmp.
cooptraj_add_unit_test(test_sensor_bag_cdr
  SOURCES test_raw_messages.cpp
  LIBS cooptraj::sensor_bag
  TIMEOUT 30)

cooptraj_add_unit_test(test_sensor_bag_recorder
  SOURCES test_sensor_recorder.cpp
  LIBS cooptraj::sensor_bag
  TIMEOUT 60)
