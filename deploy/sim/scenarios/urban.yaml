# cooptraj-sim's urban scenario: traffic on a real road network, the Lanelet2
# mapping example of Karlsruhe (../shared/data/maps/lanelet2, see its README),
# read in the local ENU frame at `origin` (its busiest junction). Vehicles are
# routed at random over the lane graph, follow one another (IDM), slow for
# bends and take each junction in the order they would arrive, queueing behind
# the stop line while a crossing or merging lanelet is taken (urban_traffic.hpp).
# The map's traffic lights (the busiest junction's six heads) run a fixed-time
# plan: conflicting movements never green together; red and amber hold the
# approach at the stop line (signals.csv: what each head showed when).
# Cyclists ride in the traffic (0.8 m right of their lane's centre line); pedestrians walk the
# sidewalks found beside the kerbs of the rightmost lanes (sim/include/cooptraj/sim/pedestrians.hpp).
# Two CAVs drive their own routes; a roadside unit stands at the junction's corner.
# Any other network works the same: `--set road.network=FILE` (.osm or .xodr),
# with an `origin` near it and the RSU's rsu_x_m / rsu_y_m in that frame.
# Not simulated yet: parked cars, pedestrians crossing the road, lane changes
# and roadside clutter. Every key is optional (defaults in
# sim/include/cooptraj/sim/scenario.hpp).
name: urban
seed: 1
duration_s: 60
start_time_ns: 1780333200000000000   # 2026-06-01T17:00:00Z
origin: {latitude_deg: 49.0052, longitude_deg: 8.4156, altitude_m: 115.0}

road:
  network: ../../../../shared/data/maps/lanelet2/mapping_example.osm

urban:
  vehicles: 40                   # as many as fit 20 m apart away from junctions (more are left out, with a warning)
  desired_speed_mps: 13.9        # 50 km/h
  desired_speed_spread: 0.10
  max_lateral_accel_mps2: 2.0
  time_headway_s: 1.2
  min_gap_m: 2.0
  signals: true                  # the map's traffic lights run fixed-time plans (false: arrival order everywhere)
  signal_green_s: 20.0           # per phase
  signal_amber_s: 3.0
  signal_all_red_s: 2.0          # between phases: the junction clears
  cyclists: 6                    # in the traffic, kept on the network like the vehicles
  cyclist_speed_mps: 5.5         # mean desired speed (+-15 %)
  pedestrians: 24                # on the sidewalks
  pedestrian_speed_mps: 1.35     # mean walking speed (+-15 %)
  sidewalk_offset_m: 2.0         # kerb line to the middle of a sidewalk

agents:
  - id: cav1            # INS CSV export, Tesla DBC
    kind: cav
    desired_speed_mps: 13.9
    length_m: 4.7
    width_m: 1.85
    height_m: 1.45
    clock_offset_ms: 3.0
    lidar: {mount: {x: 1.3, y: 0, z: 1.85}, udp_port: 2368, latency_ms: 2.0}
    gnss: {format: ins_csv, rate_hz: 100, udp_port: 3001}
    can: {dbc: ../dbc/cooptraj_sim_tesla.dbc, mapping: ../can/cav1_tesla.yaml, udp_port: 3101}
  - id: cav2            # NovAtel SPAN, Ford DBC
    kind: cav
    desired_speed_mps: 13.9
    length_m: 4.9
    width_m: 1.85
    height_m: 1.48
    clock_offset_ms: -4.0
    lidar: {mount: {x: 1.1, y: 0, z: 1.9}, udp_port: 2369, latency_ms: 2.0}
    gnss: {format: novatel, rate_hz: 20, udp_port: 3002}
    can: {dbc: ../dbc/cooptraj_sim_ford.dbc, mapping: ../can/cav2_ford.yaml, udp_port: 3102}
  - id: rsu             # on a 5 m pole at the junction's corner (off the road, map frame)
    kind: rsu
    rsu_x_m: -13.0
    rsu_y_m: 5.4
    rsu_yaw_deg: 0
    clock_offset_ms: 1.5
    lidar: {mount: {x: 0, y: 0, z: 5.0}, udp_port: 2370, latency_ms: 2.0}
    gnss: {format: nmea, rate_hz: 1, udp_port: 3003}
