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
  kind: scripted_csv        # scripted_csv (README "Scripted drive") | sensors (the drivers below)
  path: ../demo/slice/cav1.csv   # scripted_csv: the drive (required)
  # data_dir: ../../out/sim # sensors: folder lidar.path / gnss.path / can.path are relative to
  speed: 1.0                # playback speed factor; 0 = as fast as possible (sensors: lossless, no drops)
  loop: false               # scripted_csv only
  start_at_ns: 0            # wall-clock start instant [ns since epoch]; 0 = at once
  # skip: 0s                # sensors: replay from this far into the recording, on the same timeline
# --- source.kind: sensors only (see deploy/config/sim_cav1.yaml, sim_cav2.yaml, sim_rsu.yaml) ---
# Replays (pcap, files) share one timeline: the earliest first stamp of the
# recordings maps to the start instant, each sample is due at its stamp / speed;
# message stamps stay the recording's sensor stamps.
# clock_offset: 0ms         # agent (LiDAR / CAN) clock minus GNSS time: a LiDAR stamp t takes
#                           # the pose at GNSS time t - offset; reported in AgentStatus.clock_offset_ns
# lidar:
#   input: pcap             # pcap | udp | rosbag2 (velodyne_msgs/VelodyneScan, e.g. the agent's own record:)
#   path: cav1/lidar.pcap   # pcap / rosbag2: relative to source.data_dir (required)
#   topic: ""               # rosbag2: the VelodyneScan topic; "" = every one
#   port: 0                 # pcap: this UDP port only (0 = any); udp: port to bind (0 = 2368)
#   bind_address: 0.0.0.0   # udp
#   multicast_group: ""     # udp: join this group when set
#   receive_buffer_bytes: 8388608   # udp SO_RCVBUF request
#   model: vlp32c           # vlp32c | vlp16 | hdl32e
#   calibration: ""         # calibration YAML relative to this file; "" = built-in tables
#   time_source: sensor     # sensor (us past the hour, PPS-synchronised) | receipt (capture / host time)
#   return_mode: strongest  # strongest | last | dual
#   min_range_m: 0.4        # [m]
#   max_range_m: 200.0      # [m]
#   scan_phase_deg: 0.0     # azimuth where a rotation is cut [deg]
#   complete_only: false    # drop rotations that did not start and end at the cut
#   deskew: false           # motion-correct each rotation to its stamp (ego motion from the pose buffer)
#   queue_rotations: 2      # rotations waiting for detection; when full the oldest is dropped (counted)
# gnss:
#   input: file             # file | pcap | rosbag2 | udp | tcp | serial | none (then fixed_pose is required)
#   format: auto            # auto (NovAtel + NMEA) | novatel | nmea | ins_csv (input: file or rosbag2)
#   path: cav1/ins.csv      # file / pcap / rosbag2: relative to source.data_dir (required)
#   topic: ""               # rosbag2: the cooptraj_msgs/RawBytes topic; "" = the only one
#   host: 127.0.0.1         # tcp
#   port: 0                 # pcap: filter (0 = any); udp: bind port, tcp: server port (0 = 3001)
#   device: /dev/ttyUSB0    # serial (required there)
#   baud: 115200            # serial
#   stamp: sensor           # sensor | receive: which time stamps ego states and poses
#   imu_rate_hz: 100        # NovAtel CORRIMUDATA rate [Hz]
#   ins_time: gps           # INS CSV time column: gps | gps_week (with a week column) | unix | unix_ns
#   ins_heading: azimuth    # INS CSV heading: azimuth (0 north, clockwise) | enu (0 east, CCW)
#   ins_angles: deg         # INS CSV angles: deg | rad
#   ins_pitch: nose_up      # INS CSV pitch sign: nose_up | nose_down positive
#   ins_columns: {}         # INS CSV header names by field, e.g. {time: GPSTime, week: GPSWeek, latitude: 'Lat (deg)'};
#                           # fields: time week latitude longitude altitude roll pitch heading velocity_east
#                           # velocity_north velocity_up velocity_down fix_quality std_east std_north std_up
#                           # (defaults: OXTS-style Time, Lat, Long, Alt, Roll, Pitch, Heading, VelEast, ...)
#   buffer_samples: 6000    # pose buffer capacity [samples]
#   max_extrapolation: 100ms  # a pose lookup may go this far past the first / last sample
#   max_gap: 1s             # no interpolation across a larger gap between samples
#   wait_for_pose: 300ms    # a rotation ahead of the GNSS data waits this long, then is dropped (counted)
# fixed_pose:               # surveyed pose of the body origin (RSU: pole foot); replaces GNSS
#   latitude_deg: 34.07
#   longitude_deg: -118.44
#   altitude_m: 100.0       # above the WGS84 ellipsoid [m]
#   roll_deg: 0.0
#   pitch_deg: 0.0          # nose down positive
#   yaw_deg: 0.0            # ENU yaw: 0 = east, counter-clockwise [deg]
# can:
#   input: none             # none | log (candump -l) | rosbag2 (can_msgs/Frame) | socketcan
#   path: cav1/can.log      # log / rosbag2: relative to source.data_dir (required)
#   topic: ""               # rosbag2: the can_msgs/Frame topic; "" = the only one
#   interface: can0         # socketcan (a kernel without AF_CAN fails with one clear error)
#   dbc: ../sim/dbc/cooptraj_sim_tesla.dbc     # relative to this file (required unless none)
#   mapping: ../sim/can/cav1_tesla.yaml        # YAML with a VehicleStateConfig (required unless none)
#   mapping_section: vehicle_state             # dotted key of it in `mapping`
#   stamp: sensor_else_receive                 # receive | sensor | sensor_else_receive
#   publish_period: 20ms    # at most one VehicleState per period
# detection:                # cooptraj::edge::DetectionStageConfig (detection_stage.hpp):
#   backend: geometric      # geometric (detection::Detector) | cnn_seg (bring your own weights: cnn_seg: {model_path: ...})
#   ground: {sensor_height_m: 1.9}   # and every detection::DetectorConfig key at this level:
#                           # roi, ground, cluster, box, keep_unknown, min_score,
#                           # box: {expand_partial_views: true, expand_only_if_hidden: true (a side of a partial
#                           #   view grows to the class's typical size only where the LiDAR could not have seen
#                           #   its continuation: head-on, or a nearer return in front of it; five simulated
#                           #   drives: fused position RMSE 0.301 -> 0.265 m on seed 1), occlusion_margin_m: 0.5,
#                           #   occlusion_sector_deg: 0.2, ...: detector_config.hpp BoxFitConfig},
#                           # max_overlap_of_smaller (0.5: a box this much inside one of more points is dropped),
#                           # seam_gap (20ms: a cluster whose firing times have a longer gap lies on the
#                           # rotation seam, smeared between two instants; only its larger side is fitted),
#                           # seam_twin_speed_mps (40: of two boxes at opposite ends of the rotation closer than
#                           # half the longer box + this speed x their capture gap, the one of fewer points goes)
# record:                   # raw sensor streams -> rosbag2 bag, from the drivers (off without a directory)
#   directory: ""           # bag directory (must not exist or be empty), relative to the working directory
#   topic_prefix: ""        # ROS namespace; "" = /<agent.id> (topics .../velodyne_packets, .../gnss/raw, .../can/frames)
#   max_bag_size_mib: 0     # start a new .db3 at this size; 0 = never
#   max_bag_duration: 0s    # start a new .db3 after this much receive time; 0 = never
#   commit_interval: 200ms  # a crash loses at most this much
# camera:                   # optional: JPEG frames on topics.camera_image, recorded with record: (not used by detection)
#   source: /dev/video0     # V4L2 device ("/dev/videoN" or "N") or a video file relative to source.data_dir
#   frame_id: camera_front  # header.frame_id; the recorded topic is /<id>/<frame_id>/image_raw/compressed
#   fps: 0                  # requested rate; width, height, fourcc, jpeg_quality, stamp_source, file_realtime:
#                           # see edge_agent/lib/camera/include/cooptraj/camera/camera.hpp
# fault:                    # injected faults for robustness runs (off by default)
#   pose_noise_m: 0.0       # Gaussian error (sigma) of each frame's sensor pose, x and y [m]
#   pose_noise_deg: 0.0     # ... and of its yaw [deg]
#   extra_latency: 0ms      # added to each frame's receive stamp (a slow link, as a data-clock server sees it)
#   seed: 1
# topics:                   # topic names
#   detections: cooptraj/detections
#   ego_state: cooptraj/ego_state
#   vehicle_state: cooptraj/vehicle_state
#   agent_status: cooptraj/agent_status
#   camera_image: cooptraj/camera/image
# qos:                      # QoS profile per topic: reliable | sensor_stream
#   detections: reliable
#   ego_state: reliable
#   vehicle_state: reliable
#   agent_status: reliable
#   camera_image: sensor_stream
status_period: 1s           # AgentStatus heartbeat
wait_for_subscribers: 5s    # wait for a detections reader before starting
linger: 1s                  # keep writers alive after the last frame
log:
  level: info               # trace | debug | info | warn | error | critical | off
  console: true
  file: ""                  # also append to this file
  flush_level: warn
