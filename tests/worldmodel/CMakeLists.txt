# World model tests: ASCII-art maps, real Lanelet2 maps from ../shared/data
# (skipped visibly when absent), malformed maps, topology, Frenet, the
# and the frenet subcommand (on the simulator's generated freeway).
cooptraj_add_unit_test(test_worldmodel
  SOURCES test_osm_loading.cpp test_topology.cpp test_frenet.cpp test_real_maps.cpp
  LIBS cooptraj::worldmodel)

# The `fusion_server frenet` subcommand, run in-process on files in a temp directory.
cooptraj_add_unit_test(test_cmd_frenet
  SOURCES test_cmd_frenet.cpp ${PROJECT_SOURCE_DIR}/tools/app/cmd_frenet.cpp
  LIBS cooptraj::worldmodel cooptraj::map_file cooptraj::sim cooptraj::app CLI11::CLI11)
target_include_directories(test_cmd_frenet PRIVATE ${PROJECT_SOURCE_DIR}/tools/app)

# OpenDRIVE maps against an independent evaluation of the .xodr formulas
# (xodr_reference.*, with its own self-checks), on ../shared/data/maps/opendrive.
find_package(pugixml REQUIRED)
cooptraj_add_unit_test(test_opendrive
  SOURCES test_opendrive.cpp test_xodr_reference.cpp xodr_reference.cpp
  LIBS cooptraj::worldmodel cooptraj::map_file pugixml::pugixml)
