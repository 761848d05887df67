# common/: one target per module.
#   core    - pure: time, clock, status/error, geometry (SE(3), paper eqs), oriented boxes, messages
#   geodesy - pure: lat/lon/alt <-> UTM, local ENU map frame (GeographicLib)
#   config  - YAML -> validated structs with file/line/key errors (yaml-cpp)
#   log     - spdlog set-up and rate-limited warnings
#   dds     - adapter: typed and raw pub/sub over Fast DDS or Cyclone DDS
#   app     - app layer of the programs: stop signal, shared config sections, main wrapper
#   service - systemd's service notifications (Type=notify: ready, watchdog, status, stopping)
#   bag     - rosbag2 (sqlite3) recording and replay of raw CDR samples (cooptraj-bag)
#   worldmodel - the map library: Lanelet2 OSM I/O and the world model (topology,
#             spatial index, lane queries, Frenet); linked by the fusion server and the simulator
add_subdirectory(core)
add_subdirectory(geodesy)
add_subdirectory(worldmodel)
add_subdirectory(config)
add_subdirectory(log)
add_subdirectory(dds)
add_subdirectory(app)
add_subdirectory(service)
add_subdirectory(bag)
