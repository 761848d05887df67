# cooptraj_worldmodel: the Lanelet2 world model (pure library).
#   lanelet_map.hpp  the in-memory map (points, line strings, lanelets, areas, regulatory elements)
#   osm.hpp          Lanelet2 OSM parsing from text / std::istream and writing to std::ostream
#   opendrive.hpp    OpenDRIVE (.xodr) parsing, analytic geometry, lanelets, geoReference (PROJ)
#   world_model.hpp  topology, spatial index, lane queries, Frenet coordinates
#   junctions.hpp    drivable successors, lanelets that cross or merge, turn movements through junctions
# No file access in cooptraj_worldmodel: cooptraj_map_file (map_file.hpp) opens the files.
find_package(pugixml REQUIRED)
find_package(PROJ REQUIRED CONFIG)

add_library(cooptraj_worldmodel
  src/lanelet_map.cpp
  src/osm_reader.cpp
  src/osm_writer.cpp
  src/opendrive_parser.cpp
  src/opendrive_geometry.cpp
  src/opendrive_lanelets.cpp
  src/opendrive_load.cpp
  src/world_model.cpp
  src/junctions.cpp
  src/world_model_geometry.cpp
  src/spatial_index.cpp
  src/routing.cpp
  src/frenet.cpp)
add_library(cooptraj::worldmodel ALIAS cooptraj_worldmodel)
target_include_directories(cooptraj_worldmodel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_worldmodel
  PUBLIC cooptraj::common cooptraj::geodesy
  PRIVATE pugixml::pugixml PROJ::proj ${GeographicLib_LIBRARIES})
target_include_directories(cooptraj_worldmodel PRIVATE ${GeographicLib_INCLUDE_DIRS})
cooptraj_set_warnings(cooptraj_worldmodel)

# cooptraj_map_file: the file adapter (reads .osm / .xodr from disk for the applications).
add_library(cooptraj_map_file src/map_file.cpp)
add_library(cooptraj::map_file ALIAS cooptraj_map_file)
target_link_libraries(cooptraj_map_file PUBLIC cooptraj::worldmodel)
cooptraj_set_warnings(cooptraj_map_file)
