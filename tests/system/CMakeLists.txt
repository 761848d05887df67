# System tests: start the real programs from build/bin and count what arrives.
cooptraj_add_test(test_vertical_slice LABEL system
  SOURCES test_vertical_slice.cpp
  LIBS cooptraj::dds nlohmann_json::nlohmann_json
  TIMEOUT 120)
target_include_directories(test_vertical_slice PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# The live-view test decodes Chromium's screenshot.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_include_directories(test_vertical_slice SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(test_vertical_slice PRIVATE ${OpenCV_LIBS})
# The programs under test must be built first.
add_dependencies(test_vertical_slice edge_agent fusion_server cooptraj-bag)

# edge_agent on simulated sensor recordings (cooptraj-sim -> edge_agent -> DDS reader).
cooptraj_add_test(test_edge_agent_sensors LABEL system
  SOURCES test_edge_agent_sensors.cpp
  LIBS cooptraj::dds cooptraj::config cooptraj::bag cooptraj::sensor_bag cooptraj::camera
  TIMEOUT 120)
target_include_directories(test_edge_agent_sensors PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_edge_agent_sensors edge_agent cooptraj-sim)

# fusion_server against scripted misbehaving agents over real DDS (NaN boxes,
# duplicates, out-of-order frames, a jumping clock, a wrong frame convention).
cooptraj_add_test(test_bad_agents LABEL system
  SOURCES test_bad_agents.cpp
  LIBS cooptraj::dds nlohmann_json::nlohmann_json
  TIMEOUT 120)
target_include_directories(test_bad_agents PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_bad_agents fusion_server)

# fusion_server against hostile agents (a 10x flood, a clock jumping back, raw
# malformed CDR, two vehicles with one id, an agent leaving and returning) and kill -9.
cooptraj_add_test(test_hostile_agents LABEL system
  SOURCES test_hostile_agents.cpp
  LIBS cooptraj::dds nlohmann_json::nlohmann_json fastrtps fastcdr
  TIMEOUT 120)
target_include_directories(test_hostile_agents PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_hostile_agents fusion_server)

# fusion_server with DDS Security: an authenticated agent's boxes arrive, an intruder's do not.
cooptraj_add_test(test_secure_daemons LABEL system
  SOURCES test_secure_daemons.cpp
  LIBS cooptraj::dds
  TIMEOUT 60)
target_include_directories(test_secure_daemons PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_secure_daemons fusion_server)

# fusion_server batch: a live run over DDS, its recording and the agents' raw
# sensor recordings processed offline give the same table (fusion_server compare).
cooptraj_add_test(test_batch LABEL system
  SOURCES test_batch.cpp
  LIBS cooptraj::dds nlohmann_json::nlohmann_json
  TIMEOUT 240)
target_include_directories(test_batch PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_batch edge_agent fusion_server cooptraj-tools cooptraj-sim cooptraj-bag)

# The Debian packages (cpack) and the services: contents, dependencies, maintainer scripts, dpkg's
# dry run, systemd-analyze verify / security of the units, and the Type=notify protocol of the daemon.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME system_packages
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_packages.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(system_packages PROPERTIES LABELS system TIMEOUT 300 RUN_SERIAL TRUE)
  # The packages installed on a systemd booted as PID 1 of new namespaces in a throw-away overlay of `/`: the
  # services start (Type=notify), outlive 2.5 watchdog periods, log to the journal, run hardened, stop cleanly
  # and go with `dpkg --purge`; the host's mounts are unchanged (needs root; skips otherwise).
  add_test(NAME system_services
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_services.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(system_services PROPERTIES LABELS system TIMEOUT 300 RUN_SERIAL TRUE)
  # An agent and the server in two network namespaces joined by a veth pair: multicast discovery and
  # unicast initial peers, both vendors, with the shipped network profiles (needs root; skips otherwise).
  add_test(NAME system_two_hosts
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_network.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(system_two_hosts PROPERTIES LABELS system TIMEOUT 300)
  # ./run demo --live, 15 s: live UDP sensors -> live agents -> live-clock server, against the replay of
  # the same drive. Real time: alone on the machine (and the simulator's fixed UDP ports).
  add_test(NAME system_live_demo
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_live_demo.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(system_live_demo PROPERTIES LABELS system TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# fusion_server map build + map eval: cooptraj-sim drive with a GNSS outage -> point-cloud map -> scored.
cooptraj_add_test(test_map_build LABEL system
  SOURCES test_map_build.cpp
  LIBS cooptraj::hdmap nlohmann_json::nlohmann_json
  TIMEOUT 240)
target_include_directories(test_map_build PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_map_build cooptraj-tools cooptraj-sim)

# 100 agents x 50 boxes at 10 Hz over real DDS on loopback (25 agents per process), shortened to 20 s:
# tick p99 < 100 ms, no frame lost between the agents' writers and the engine, resident memory flat after
# warm-up (cooptraj-soak exits non-zero otherwise). Alone on the machine: it measures time.
add_test(NAME system_soak
  COMMAND cooptraj-soak --agents 100 --per-process 25 --boxes 50 --rate 10 --duration 20 --warmup 8
          --domain 200 --metrics-port 18473 --out ${CMAKE_CURRENT_BINARY_DIR}/soak
          --fastdds-profiles ${PROJECT_SOURCE_DIR}/deploy/dds/fastdds_profiles.xml)
set_tests_properties(system_soak PROPERTIES LABELS system TIMEOUT 120 RUN_SERIAL TRUE)

# Every program fed the audit's bad inputs (damaged pcap / pcapng records, malformed PCD, absurd
# calibrations, byte-order marks, overflowing DBC scales, an empty agents list, a file as the output
# folder, a full or read-only output disk): one clear error or a counted skip. A few seconds.
cooptraj_add_test(test_bad_inputs LABEL system
  SOURCES test_bad_inputs.cpp
  LIBS cooptraj::server_runtime cooptraj::app cooptraj::common
  TIMEOUT 60)
target_include_directories(test_bad_inputs PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/fusion_server/app)
add_dependencies(test_bad_inputs edge_agent fusion_server cooptraj-tools cooptraj-sim)
