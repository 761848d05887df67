# CAV2 of the cooptraj-sim default scenario (the paper's Ford Fusion): VLP-32C pcap,
# NovAtel SPAN binary INSPVAX at 20 Hz (+ BESTPOSA once a second), Ford CAN log.
# Replays a simulator output folder:
#   build/bin/cooptraj-sim --scenario default --duration 60 --seed 1 --out out/sim
#   build/bin/edge_agent run -c deploy/config/sim_cav2.yaml --set source.data_dir=$PWD/out/sim
# Every key is documented in edge_agent.yaml; paths are relative to this file.
agent:
  id: cav2
  kind: cav
  lidar_frame_id: lidar
  lidar_mount: {x: 1.1, y: 0.0, z: 1.9, roll: 0.0, pitch: 0.0, yaw: 0.0}   # T_base_lidar (manifest.yaml)
map_frame:
  kind: local_enu           # the simulator's map frame (manifest.yaml map_frame)
  origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 100.0}
dds:
  vendor: fastdds
  domain_id: 0
  config_file: ../dds/fastdds_profiles.xml
  fastdds_participant_profile: cooptraj_participant
source:
  kind: sensors
  data_dir: ../../out/sim   # the simulator's --out folder (override with --set source.data_dir=...)
  speed: 1.0                # 1 = real time, 0 = as fast as possible
clock_offset: -4ms          # agent (LiDAR/CAN) clock minus GPS time (scenario clock_offset_ms)
lidar:
  input: pcap
  path: cav2/lidar.pcap
  model: vlp32c
  time_source: sensor       # packet us-past-the-hour (PPS-synchronised sensor)
  scan_phase_deg: 0.0
  deskew: true              # points to the pose at the rotation start (the ego moves ~2.7 m per rotation)
  queue_rotations: 2
gnss:
  input: file
  format: novatel
  path: cav2/novatel.log
  max_extrapolation: 100ms
  wait_for_pose: 300ms
can:
  input: log
  path: cav2/can.log
  dbc: ../sim/dbc/cooptraj_sim_ford.dbc
  mapping: ../sim/can/cav2_ford.yaml
  mapping_section: vehicle_state
  publish_period: 20ms
detection:
  # Points to 120 m (default 80 m): the VLP-32C sees freeway trucks that far with >= 20 returns.
  # Batch of the default drive, seeds 1 / 2: fused MOTA 0.821 -> 0.880 / 0.795 -> 0.869 at 100 m;
  # 100 -> 120 m with the tracker's duplicate merging, seeds 1-5 post-processed: mean 0.921 -> 0.939.
  roi: {max_range_m: 120.0}
  ground: {sensor_height_m: 1.9}
  # The simulator's vehicles are boxes: a box seen end-on is one plane, which on real data is
  # a wall or fence (box.min_vehicle_spread_m, default 0.12 m); off until the simulator's
  # vehicles have real silhouettes (seed 1: CAV1 detection recall 0.955 with it off, 0.756 on).
  box: {min_vehicle_spread_m: 0.0}
topics:
  detections: cooptraj/detections
  ego_state: cooptraj/ego_state
  vehicle_state: cooptraj/vehicle_state
  agent_status: cooptraj/agent_status
qos:
  detections: reliable
  ego_state: reliable
  vehicle_state: reliable
  agent_status: reliable
status_period: 1s
wait_for_subscribers: 5s
linger: 1s
log:
  level: info
