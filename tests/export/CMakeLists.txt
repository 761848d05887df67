# NGSIM / highD exports: relations against the simulator's analytic freeway, file columns and units.
cooptraj_add_unit_test(test_trajectory_export
  SOURCES test_trajectory_export.cpp
  LIBS cooptraj::export cooptraj::sim)
