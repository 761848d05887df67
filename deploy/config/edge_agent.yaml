# edge_agent configuration (every key; defaults shown where a key is optional).
# Paths are relative to this file. Durations take a unit: 500ms, 2s, 1min.
agent:
  id: cav1                  # required: unique on the domain
  kind: cav                 # cav | rsu
  lidar_frame_id: lidar     # frame id of the published boxes
  lidar_mount:              # T_base_lidar: LiDAR pose in the vehicle body frame [m, rad]
    {x: 1.0, y: 0.0, z: 1.8, roll: 0.0, pitch: 0.0, yaw: 0.0}
map_frame:
  kind: utm                 # utm (the paper's map frame) | local_enu
  origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 0.0}
  utm_zone: 0               # 0 = the origin's standard zone
dds:
  vendor: fastdds           # fastdds | cyclonedds
  domain_id: 0
  config_file: ../dds/fastdds_profiles.xml   # Cyclone: ../dds/cyclonedds.xml
  fastdds_participant_profile: cooptraj_participant
source:
  kind: scripted_csv        # the built-in source (see README "Scripted drive")
  path: ../demo/slice/cav1.csv
  speed: 1.0                # playback speed factor; 0 = as fast as possible
  loop: false
status_period: 1s           # AgentStatus heartbeat
wait_for_subscribers: 5s    # wait for a detections reader before starting
linger: 1s                  # keep writers alive after the last frame
log:
  level: info               # trace | debug | info | warn | error | critical | off
  console: true
  file: ""                  # also append to this file
  flush_level: warn
