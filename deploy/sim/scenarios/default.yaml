# The built-in default scenario of cooptraj-sim (the paper's experiment):
# 3 km of three-lane freeway with an 800 m curve, an on-ramp, a 1 % grade;
# 60 surrounding vehicles (IDM + MOBIL); CAV1 and CAV2 (40 m behind it in the
# same lane for the first 40 s) and a roadside unit on a 5 m pole at the merge.
# Every key is optional (the defaults are in sim/include/cooptraj/sim/scenario.hpp);
# run `cooptraj-sim --scenario FILE ...` with a copy to change it.
name: default
seed: 1
duration_s: 60
start_time_ns: 1780333200000000000   # 2026-06-01T17:00:00Z
origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 100.0}

road:
  grade: 0.01
  shoulder_width_m: 3.0
  freeway:
    lanes: 3
    lane_width_m: 3.7
    straight_in_m: 1200
    curve_radius_m: 800
    curve_angle_rad: 0.5
    straight_out_m: 1400
    start_heading_rad: 0.3
    on_ramp: true
    ramp_entry_length_m: 150
    ramp_merge_start_m: 450
    acceleration_length_m: 250
    taper_length_m: 80

traffic:
  vehicles: 60
  window_behind_m: 400
  window_ahead_m: 900
  desired_speed_min_mps: 24
  desired_speed_max_mps: 33
  ramp_interval_s: 6
  slowdowns:
    - {at_s: 18, duration_s: 8, target_speed_mps: 16, lane: 2, ahead_m: 120}
    - {at_s: 35, duration_s: 6, target_speed_mps: 18, lane: 1, ahead_m: 60}

agents:
  - id: cav1            # the paper's Tesla: INS CSV export, Tesla DBC
    kind: cav
    lane: 2
    start_u_m: 240
    desired_speed_mps: 27
    length_m: 4.7
    width_m: 1.85
    height_m: 1.45
    clock_offset_ms: 3.0
    lidar: {mount: {x: 1.3, y: 0, z: 1.85}, udp_port: 2368, latency_ms: 2.0}
    gnss: {format: ins_csv, rate_hz: 100, udp_port: 3001}
    # GNSS degradation (mapping tests; none by default), seconds into the run:
    #   gnss: {degradation: {outages: [{start_s: 20, end_s: 40}], rtk_float: [{start_s: 0, end_s: 20}],
    #          rtk_float_sigma_m: 0.3, multipath: [{at_s: 50, duration_s: 2, east_m: 3, north_m: 0, up_m: 0}]}}
    can: {dbc: ../dbc/cooptraj_sim_tesla.dbc, mapping: ../can/cav1_tesla.yaml, udp_port: 3101}
  - id: cav2            # the paper's Ford Fusion: NovAtel SPAN, Ford DBC
    kind: cav
    lane: 2
    start_u_m: 195
    desired_speed_mps: 27
    length_m: 4.9
    width_m: 1.85
    height_m: 1.48
    follow: cav1
    follow_gap_m: 40
    follow_until_s: 40
    clock_offset_ms: -4.0
    lidar: {mount: {x: 1.1, y: 0, z: 1.9}, udp_port: 2369, latency_ms: 2.0}
    gnss: {format: novatel, rate_hz: 20, udp_port: 3002}
    can: {dbc: ../dbc/cooptraj_sim_ford.dbc, mapping: ../can/cav2_ford.yaml, udp_port: 3102}
  - id: rsu             # roadside unit on a 5 m pole beside the merge
    kind: rsu
    rsu_u_m: 560
    rsu_offset_m: 22
    clock_offset_ms: 1.5
    lidar: {mount: {x: 0, y: 0, z: 5.0}, udp_port: 2370, latency_ms: 2.0}
    gnss: {format: nmea, rate_hz: 1, udp_port: 3003}

clutter:
  trees: 40
  buildings: 10
  sign_posts: 14
  barriers: 12
  bins: 8
  min_offset_m: 1.5
  max_offset_m: 45
