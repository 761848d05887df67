# cooptraj_worldmodel: the Lanelet2 world model (pure library).
#   lanelet_map.hpp  the in-memory map (points, line strings, lanelets, areas, regulatory elements)
#   osm.hpp          Lanelet2 OSM parsing from text / std::istream and writing to std::ostream
#   world_model.hpp  topology, spatial index, lane queries, Frenet coordinates
# No file access: the caller opens files (tools/app/cmd_frenet.cpp, the server's map loader).
find_package(pugixml REQUIRED)

add_library(cooptraj_worldmodel
  src/lanelet_map.cpp
  src/osm_reader.cpp
  src/osm_writer.cpp
  src/world_model.cpp)
add_library(cooptraj::worldmodel ALIAS cooptraj_worldmodel)
target_include_directories(cooptraj_worldmodel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cooptraj_worldmodel
  PUBLIC cooptraj::common cooptraj::geodesy
  PRIVATE pugixml::pugixml ${GeographicLib_LIBRARIES})
target_include_directories(cooptraj_worldmodel PRIVATE ${GeographicLib_INCLUDE_DIRS})
cooptraj_set_warnings(cooptraj_worldmodel)
