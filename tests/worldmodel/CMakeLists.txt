# World model tests: ASCII-art maps, sparse lanelets through the spatial index, real Lanelet2 maps from ../shared/data
# (skipped visibly when absent), malformed maps, topology, Frenet, the
# and the frenet subcommand (on the simulator's generated freeway).
cooptraj_add_unit_test(test_worldmodel
  SOURCES test_osm_loading.cpp test_topology.cpp test_frenet.cpp test_real_maps.cpp test_spatial_index.cpp
  LIBS cooptraj::worldmodel)

# The `fusion_server frenet` subcommand, run in-process on files in a temp directory.
cooptraj_add_unit_test(test_cmd_frenet
  SOURCES test_cmd_frenet.cpp ${PROJECT_SOURCE_DIR}/tools/app/cmd_frenet.cpp
  LIBS cooptraj::worldmodel cooptraj::map_file cooptraj::sim cooptraj::app CLI11::CLI11)
target_include_directories(test_cmd_frenet PRIVATE ${PROJECT_SOURCE_DIR}/tools/app)

# OpenDRIVE maps against an independent evaluation of the .xodr formulas
# (xodr_reference.*, with its own self-checks), on ../shared/data/maps/opendrive.
find_package(pugixml REQUIRED)
# Synthetic city grids (tests/support/xodr_grid.hpp) stand in for large junction networks.
cooptraj_add_unit_test(test_opendrive
  SOURCES test_opendrive.cpp test_xodr_reference.cpp test_xodr_grid.cpp xodr_reference.cpp
  LIBS cooptraj::worldmodel cooptraj::map_file cooptraj::sim pugixml::pugixml)
target_include_directories(test_opendrive PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# Fuzzer: bytes -> OpenDRIVE parser -> lanelets -> world model, seeded with
# small hand-written maps of each construct (fuzz_seeds/opendrive: line, arc,
# spiral, poly3, paramPoly3, lane offset, sections, a junction, LHT, border
# lanes) and the small shared .xodr maps, cut to MAX_LEN: a whole map takes
# ~30 ms here and a corpus of them ran at 2-26 inputs/s (Town01's megabyte is
# left out).
set(opendrive_seeds ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds/opendrive)
file(MAKE_DIRECTORY ${opendrive_seeds})
foreach(f e6mini jolengatan straight_500m_signs soderleden highway_example_with_merge_and_split fabriksgatan)
  if(EXISTS ${COOPTRAJ_SHARED_DATA_DIR}/maps/opendrive/${f}.xodr)
    file(COPY ${COOPTRAJ_SHARED_DATA_DIR}/maps/opendrive/${f}.xodr DESTINATION ${opendrive_seeds})
  endif()
endforeach()
set(wm_src ${PROJECT_SOURCE_DIR}/common/worldmodel/src)
cooptraj_add_fuzzer(fuzz_opendrive
  SOURCES fuzz_opendrive.cpp ${wm_src}/opendrive_parser.cpp ${wm_src}/opendrive_geometry.cpp
          ${wm_src}/opendrive_lanelets.cpp ${wm_src}/lanelet_map.cpp ${wm_src}/world_model.cpp
          ${wm_src}/world_model_geometry.cpp ${wm_src}/spatial_index.cpp ${wm_src}/routing.cpp
          ${wm_src}/frenet.cpp
          ${PROJECT_SOURCE_DIR}/common/geodesy/src/geodesy.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/geometry.cpp ${PROJECT_SOURCE_DIR}/common/core/src/oriented_box.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/common/worldmodel/include ${PROJECT_SOURCE_DIR}/common/geodesy/include
           /usr/include/eigen3
  LIBS -lpugixml -lGeographicLib
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/opendrive ${opendrive_seeds}
  MAX_LEN 8192
  SECONDS 5)

# Fuzzer: bytes -> Lanelet2 OSM reader (strict and lenient), seeded with small
# maps of both coordinate kinds and the shared ones (cut to MAX_LEN).
cooptraj_add_fuzzer(fuzz_osm
  SOURCES fuzz_osm.cpp ${wm_src}/osm_reader.cpp ${wm_src}/lanelet_map.cpp
          ${PROJECT_SOURCE_DIR}/common/geodesy/src/geodesy.cpp ${PROJECT_SOURCE_DIR}/common/core/src/status.cpp
          ${PROJECT_SOURCE_DIR}/common/core/src/geometry.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/common/worldmodel/include ${PROJECT_SOURCE_DIR}/common/geodesy/include
           /usr/include/eigen3
  LIBS -lpugixml -lGeographicLib
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds/osm
        ${COOPTRAJ_SHARED_DATA_DIR}/maps/lanelet2/autoware_map_loader_test_map.osm
        ${COOPTRAJ_SHARED_DATA_DIR}/maps/lanelet2/mapping_example-debug.osm
  MAX_LEN 16384
  SECONDS 5)
