# The roadside unit of the cooptraj-sim default scenario: a VLP-32C on a 5 m pole
# beside the merge, at a fixed surveyed pose (no GNSS, no CAN). Replays a
# simulator output folder:
#   build/bin/cooptraj-sim --scenario default --duration 60 --seed 1 --out out/sim
#   build/bin/edge_agent run -c deploy/config/sim_rsu.yaml --set source.data_dir=$PWD/out/sim
# Every key is documented in edge_agent.yaml; paths are relative to this file.
agent:
  id: rsu
  kind: rsu
  lidar_frame_id: lidar
  lidar_mount: {x: 0.0, y: 0.0, z: 5.0, roll: 0.0, pitch: 0.0, yaw: 0.0}    # T_base_lidar: on the pole (manifest.yaml)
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
clock_offset: 1.5ms         # agent (LiDAR/CAN) clock minus GPS time (scenario clock_offset_ms)
lidar:
  input: pcap
  path: rsu/lidar.pcap
  model: vlp32c
  time_source: sensor       # packet us-past-the-hour (PPS-synchronised sensor)
  scan_phase_deg: 0.0
  deskew: false
  queue_rotations: 2
gnss:
  input: none               # a fixed unit: the surveyed pose below instead of its 1 Hz NMEA
fixed_pose:                 # pole foot, from manifest.yaml surveyed_pose (default scenario)
  latitude_deg: 34.070202301119402
  longitude_deg: -118.43933402182233
  altitude_m: 105.62460319781532
  roll_deg: 0.0
  pitch_deg: 0.0
  yaw_deg: 17.188733853924695   # ENU yaw (manifest heading_deg is the map-frame yaw)
can:
  input: none
detection:
  # Points to 120 m (default 80 m): the VLP-32C sees freeway trucks that far with >= 20 returns.
  # Batch of the default drive, seeds 1 / 2: fused MOTA 0.821 -> 0.880 / 0.795 -> 0.869 at 100 m;
  # 100 -> 120 m with the tracker's duplicate merging, seeds 1-5 post-processed: mean 0.921 -> 0.939.
  roi: {remove_self_vehicle: false, max_range_m: 120.0}
  ground: {sensor_height_m: 5.0}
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
