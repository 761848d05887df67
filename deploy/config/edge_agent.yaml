# edge_agent configuration: every key, each at its built-in default unless marked "(not the default)";
# agent.id, dds and source are required. Paths are relative to this file; durations take a unit
# (500ms, 2s, 1min).
#
# As written, the agent replays the scripted drive (source.kind: scripted_csv). The sensor agent
# (source.kind: sensors) takes the lines starting "#| " as well: set source.kind: sensors, drop
# source.path and remove the "#| " prefixes. Lines starting "#+ " are sections that are on when
# present (fixed_pose replaces GNSS, camera, detection.cnn_seg). Tests (ctest DeployConfig.EdgeAgentYaml*)
# check both forms against the code's defaults: the file as written, and with every "#| " and "#+ "
# line uncommented, source.kind: sensors and no source.path. deploy/config/sim_*.yaml are working
# sensor agents.
agent:
  id: cav1                  # required: unique on the domain (letters, digits, _ - .)
  kind: cav                 # cav | rsu
  lidar_frame_id: lidar     # frame id of the published boxes
  lidar_mount:              # T_base_lidar: LiDAR pose in the vehicle body frame [m, rad]
    x: 1.0                  # forward (not the default: 0)
    y: 0.0                  # left
    z: 1.8                  # up (not the default: 0)
    roll: 0.0
    pitch: 0.0
    yaw: 0.0
map_frame:
  kind: utm                 # utm (the paper's map frame) | local_enu
  origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 0.0}   # map origin [deg, deg, m]
  utm_zone: 0               # 0 = the origin's standard zone, else 1..60
dds:
  vendor: fastdds           # fastdds | cyclonedds
  domain_id: 0              # DDS domain, 0..232
  config_file: ../dds/fastdds_profiles.xml   # vendor XML (Cyclone: ../dds/cyclonedds.xml) (not the default: "" = vendor defaults)
  fastdds_participant_profile: cooptraj_participant   # Fast DDS participant profile in config_file
  ros2_naming: false        # true: ROS 2 names on the wire (topics rt/cooptraj/..., types cooptraj_msgs::msg::dds_::X_); every participant of a run alike
  security:                 # DDS Security (README "DDS", Security); deploy/security/make-pki.sh makes a test set
    enabled: false          # true: authenticate, check permissions, encrypt; every file below must exist
    identity_ca: ""         # identity CA certificate (PEM)
    identity_certificate: ""   # this participant's certificate (PEM), signed by identity_ca
    private_key: ""         # its private key (PEM, not encrypted)
    permissions_ca: ""      # permissions CA certificate (PEM)
    governance: ""          # domain governance, S/MIME-signed by permissions_ca (governance.p7s)
    permissions: ""         # this participant's permissions, S/MIME-signed by permissions_ca (permissions.p7s)
source:
  kind: scripted_csv        # scripted_csv (README "Scripted drive") | sensors (the "#| " lines)
  path: ../demo/slice/cav1.csv   # scripted_csv: the drive (required there; not a key of sensors)
#|   data_dir: .              # sensors: folder lidar.path / gnss.path / can.path are relative to (default: this file's folder)
  speed: 1.0                # playback speed factor; 0 = as fast as possible (sensors: lossless, no drops), <= 1000
  loop: false               # scripted_csv: start over at the end
  start_at_ns: 0            # wall-clock start instant [ns since the epoch]; 0 = at once (agents of one drive share it)
  skip: 0s                  # sensors: replay from this far into the recording, on the same timeline
# ---- source.kind: sensors ----
# Replays (pcap, files, bags) share one timeline: the earliest first stamp of the recordings maps to
# the start instant, each sample is due at its stamp / speed; messages keep the recordings' sensor stamps.
#| clock_offset: 0s           # agent (LiDAR / CAN) clock minus GNSS time: a LiDAR stamp t takes the pose at GNSS time t - offset
#| lidar:
#|   input: pcap              # pcap | udp | rosbag2 (velodyne_msgs/VelodyneScan, e.g. the agent's own record:)
#|   path: cav1/lidar.pcap    # pcap / rosbag2: relative to source.data_dir (required there)
#|   topic: ""                # rosbag2: the VelodyneScan topic; "" = every one
#|   port: 0                  # pcap: this UDP port only (0 = any); udp: port to bind (0 = 2368)
#|   bind_address: 0.0.0.0    # udp: local address to bind
#|   multicast_group: ""      # udp: join this group when set
#|   receive_buffer_bytes: 8388608   # udp: SO_RCVBUF request [bytes]
#|   model: vlp32c            # vlp32c | vlp16 | hdl32e
#|   calibration: ""          # calibration YAML, relative to this file; "" = built-in tables
#|   time_source: sensor      # sensor (us past the hour, PPS-synchronised) | receipt (capture / host time)
#|   return_mode: strongest   # strongest | last | dual
#|   min_range_m: 0.4         # returns nearer than this are dropped [m]
#|   max_range_m: 200.0       # returns farther than this are dropped [m]
#|   scan_phase_deg: 0.0      # azimuth where a rotation is cut [deg]
#|   complete_only: false     # drop rotations that did not start and end at the cut
#|   deskew: false            # motion-correct each rotation to its stamp (ego motion from the pose buffer)
#|   queue_rotations: 2       # rotations waiting for detection; when full the oldest is dropped (counted), 1..100
#| gnss:
#|   input: file              # file | pcap | rosbag2 | udp | tcp | serial | none (then fixed_pose is required)
#|   format: auto             # auto (NovAtel + NMEA) | novatel | nmea | ins_csv (a table, or rows streamed over udp / tcp / serial / pcap)
#|   path: cav1/gnss.log      # file / pcap / rosbag2: relative to source.data_dir (required there)
#|   topic: ""                # rosbag2: the cooptraj_msgs/RawBytes topic; "" = the only one
#|   host: 127.0.0.1          # tcp: server host
#|   port: 0                  # pcap: filter (0 = any); udp: bind port; tcp: server port (0 = 3001)
#|   device: ""               # serial: e.g. /dev/ttyUSB0 (required there)
#|   baud: 115200             # serial [baud]
#|   stamp: sensor            # sensor | receive: which time stamps ego states and poses
#|   imu_rate_hz: 100.0       # NovAtel CORRIMUDATA rate [Hz]
#|   ins_time: gps            # INS CSV time column: gps | gps_week (with a week column) | unix | unix_ns
#|   ins_heading: azimuth     # INS CSV heading: azimuth (0 north, clockwise) | enu (0 east, counter-clockwise)
#|   ins_angles: deg          # INS CSV angles: deg | rad
#|   ins_pitch: nose_up       # INS CSV pitch sign: nose_up | nose_down positive
#|   ins_columns: {}          # INS CSV header names by field, e.g. {time: GPSTime, week: GPSWeek, latitude: 'Lat (deg)'}
#|   ins_header: ""           # INS CSV without a header line (a stream joined late): its columns, 'Time,Lat,Long,Alt'; a header line read replaces it
#|                            # fields: time week latitude longitude altitude roll pitch heading velocity_east velocity_north
#|                            # velocity_up velocity_down fix_quality std_east std_north std_up (defaults: OXTS-style Time, Lat, Long, ...)
#|   buffer_samples: 6000     # pose buffer capacity [samples] (60 s at 100 Hz)
#|   max_extrapolation: 100ms # a pose lookup may go this far past the first / last sample
#|   max_gap: 1s              # no interpolation across a larger gap between samples
#|   wait_for_pose: 300ms     # a rotation ahead of the GNSS data waits this long, then is dropped (counted)
#+ fixed_pose:                # on when present: surveyed pose of the body origin (RSU: pole foot), replaces GNSS
#+   latitude_deg: 34.07      # required [deg]
#+   longitude_deg: -118.44   # required [deg]
#+   altitude_m: 100.0        # required: above the WGS84 ellipsoid [m]
#+   roll_deg: 0.0            # [deg]
#+   pitch_deg: 0.0           # nose down positive [deg]
#+   yaw_deg: 0.0             # ENU yaw: 0 = east, counter-clockwise [deg]
#| can:
#|   input: none              # none | log (candump -l) | rosbag2 (can_msgs/Frame) | socketcan | udp (cannelloni)
#|   path: ""                 # log / rosbag2: relative to source.data_dir (required there), e.g. cav1/can.log
#|   topic: ""                # rosbag2: the can_msgs/Frame topic; "" = the only one
#|   interface: can0          # socketcan (a kernel without AF_CAN fails with one clear error); udp: the frames' interface name
#|   port: 20000              # udp: local port of the cannelloni (version 2) datagrams, 1..65535
#|   bind_address: 0.0.0.0    # udp: local address to bind
#|   multicast_group: ""      # udp: join this group when set
#|   dbc: ""                  # DBC database, relative to this file (required unless none), e.g. ../sim/dbc/cooptraj_sim_tesla.dbc
#|   mapping: ""              # YAML with a VehicleStateConfig (required unless none), e.g. ../sim/can/cav1_tesla.yaml
#|   mapping_section: vehicle_state   # dotted key of it in `mapping`
#|   stamp: sensor_else_receive       # receive | sensor | sensor_else_receive
#|   publish_period: 20ms     # at most one VehicleState per period
#| detection:                 # cooptraj::edge::DetectionStageConfig (detection_stage.hpp), detection::DetectorConfig (detector_config.hpp)
#|   backend: geometric       # geometric (detection::Detector) | cnn_seg (bring your own weights: cnn_seg: {model_path: ...})
#+   cnn_seg:                 # on when present (needed by backend cnn_seg): Apollo-style CNN segmentation on OpenCV DNN
#+     model_path: model.caffemodel   # required: weights (README "edge_agent detect"), relative to the working directory
#+     config_path: ""        # network description (e.g. deploy.prototxt); "" = none
#+     input_name: data       # input blob
#+     offset_output: instance_pt         # centre offset output, 2 planes [m]
#+     objectness_output: category_score  # objectness output, 1 plane
#+     confidence_output: confidence_score   # positiveness output, 1 plane
#+     height_output: height_pt           # object height output, 1 plane [m]
#+     class_output: class_score          # class probabilities, num_classes planes
#+     num_classes: 5         # Apollo: unknown, small motor, big motor, non-motor, pedestrian; 1..64
#+     rows: 640              # grid cells along x (network input height), 8..4096
#+     cols: 640              # grid cells along y (network input width), 8..4096
#+     range_m: 60            # half side of the grid: it covers (-range, range] in x and y [m]
#+     min_height_m: -5       # points at or below this z are ignored [m]
#+     max_height_m: 5        # points at or above this z are ignored [m]
#+     objectness_threshold: 0.5    # object cell when objectness >= this, [0, 1]
#+     confidence_threshold: 0.1    # clusters of lower mean confidence are dropped, [0, 1]
#+     height_threshold_m: 0.5      # points above cluster height + this are dropped; < 0 keeps all [m]
#+     min_points: 3          # smaller clusters are dropped [points]
#|   roi:                     # region of interest in the LiDAR frame
#|     min_range_m: 0.5       # points at or below this horizontal range are dropped [m]
#|     max_range_m: 80.0      # points beyond this horizontal range are dropped [m]
#|     min_z_m: -10.0         # points below this height are dropped [m]
#|     max_z_m: 3.0           # points above this height are dropped [m]
#|     remove_self_vehicle: true   # drop the points inside the self-vehicle box below
#|     self_min_x_m: -2.6     # self-vehicle box, rear end [m]
#|     self_max_x_m: 2.4      # front end [m]
#|     self_min_y_m: -1.1     # right side [m]
#|     self_max_y_m: 1.1      # left side [m]
#|     self_min_z_m: -2.2     # bottom [m]
#|     self_max_z_m: 0.4      # top [m]
#|   ground:                  # polar-grid ground segmentation
#|     sensor_height_m: 1.9   # sensor above the ground under it [m] (car roof ~1.9, pole RSU ~5)
#|     sector_count: 360      # azimuth sectors (360 = 1 deg each), 4..7200
#|     bin_length_m: 1.0      # radial length of a polar cell [m]
#|     ground_threshold_m: 0.2   # a point up to this far above the local ground is ground [m]
#|     max_slope_rad: 0.15    # steepest road slope the ground may follow along a ray [rad]
#|     max_step_m: 0.2        # largest height step between ground cells (curbs) [m]
#|     obstacle_spread_m: 0.4 # a rising cell with this much z spread holds an object, not ground [m]
#|     max_obstacle_height_m: 4.5   # non-ground points higher above the local ground are dropped (canopies) [m]
#|   cluster:                 # clustering of the non-ground points
#|     backend: grid          # grid (bird's-eye grid, range-adaptive links) | pcl_euclidean (reference)
#|     cell_size_m: 0.2       # bird's-eye cell edge [m]
#|     base_distance_m: 0.3   # link distance across the line of sight at range 0 [m]
#|     distance_per_range: 0.012   # its growth per metre of range [m/m]
#|     max_distance_m: 1.2    # its cap [m]
#|     radial_base_distance_m: 1.0     # link distance along the line of sight at range 0 [m]
#|     radial_distance_per_range: 0.07 # its growth per metre of range [m/m]
#|     radial_max_distance_m: 2.0      # its cap [m]
#|     radial_height_tolerance_m: 0.3  # beyond the cross distance, cells link only when their tops differ by at most this [m]
#|     pcl_tolerance_m: 0.5   # pcl_euclidean: fixed 3D tolerance [m]
#|     split_levels: 1        # a cluster too large for any road user is clustered again on a finer grid, this many times; 0 = off
#|     split_scale: 0.6       # a split level's cross link distances / the level before's (along: its square) [-]
#|     split_min_vehicle_length_m: 2.5   # a split piece (not pedestrian / cyclist) is kept only this long or longer [m]
#|     split_side_by_side: true          # cut a cluster of two people side by side in two (a car's rear width, one person deep)
#|     side_by_side_valley_ratio: 0.35   # the cut's 0.2 m window holds at most this share of each side's fullest [-]
#|     side_by_side_head_drop_m: 0.25    # ... and its top lies this far (and 1.5 beam steps) below both sides' tops [m]
#|     min_points: 4          # smaller clusters are dropped (counted) [points]
#|     max_points: 40000      # larger clusters are dropped (counted) [points]
#|   box:                     # box fitting
#|     heading: three_point   # three_point (paper) | l_shape (Zhang et al. 2017) | min_area_rect
#|     leg_support_distance_m: 0.2   # three_point: a point this close to a leg supports it [m]
#|     face_sector_m: 0.1            # three_point: the returns nearest the sensor per sector this wide (at the cluster's range) form its near face [m]
#|     face_min_length_m: 1.0        # ... a face spans at least this [m]
#|     face_max_rms_m: 0.08          # ... and lies this close (RMS) to its line (a quarter dropped as strays) [m]; 0 = off
#|     face_min_points: 4            # ... over at least this many sectors
#|     face_override_deg: 10.0       # a face no wider than a vehicle gives the heading when the three-point one is further off [deg]
#|     lshape_angle_step_rad: 0.0175 # l_shape: heading search step (~1 deg) [rad]
#|     lshape_min_distance_m: 0.01   # l_shape: closeness floor d0 [m]
#|     expand_partial_views: true    # grow vehicle and pedestrian boxes to the class's typical size away from the sensor
#|     expand_only_if_hidden: true   # ... only along sides the LiDAR could not have seen (occlusion map)
#|     occlusion_margin_m: 0.5       # a return up to this much behind the continuation hides it too [m]
#|     occlusion_sector_deg: 0.2     # azimuth sectors of the occlusion map (~ the LiDAR's resolution) [deg]
#|     max_ground_gap_m: 0.6         # extend the box bottom to the local ground when this close [m]
#|     max_footprint_m: 25.0         # longer clusters (walls, buildings) are dropped (counted) [m]
#|     min_vehicle_spread_m: 0.12    # a car / truck must not be one plane: bird's-eye spread across its main axis below this = a wall [m]; 0 = off
#|     max_vehicle_surface_scatter: 0.08   # a car / truck has smooth panels: median share of the local spread off the best plane above this = vegetation; 0 = off
#|     surface_scatter_radius_m: 0.4 # neighbourhood of that test [m]
#|     min_tall_vehicle_fill: 0.3    # a van / truck is solid: fewer returns than this share of a solid silhouette's = a tree, pole or people; 0 = off
#|     tall_vehicle_height_m: 1.9    # clusters taller than this (95th percentile of their points) take that test [m]
#|     edge_tolerance_m: 0.2         # fit quality: points within this of the box edge [m]
#|     # class sizes (footprint as seen, length >= width) [m]; typical_*: a partial view grows to at least this
#|     pedestrian: {min_length_m: 0.0, max_length_m: 1.2, max_width_m: 1.0, min_height_m: 1.2, max_height_m: 2.2, typical_length_m: 0.8, typical_width_m: 0.6}
#|     cyclist: {min_length_m: 1.2, max_length_m: 2.2, max_width_m: 0.9, min_height_m: 1.3, max_height_m: 2.2, typical_length_m: 1.8, typical_width_m: 0.7}
#|     car: {min_length_m: 1.2, max_length_m: 6.2, max_width_m: 2.4, min_height_m: 0.9, max_height_m: 2.2, typical_length_m: 4.5, typical_width_m: 1.8}
#|     van: {min_length_m: 3.5, max_length_m: 6.5, max_width_m: 2.4, min_height_m: 0.9, max_height_m: 2.8, typical_length_m: 5.2, typical_width_m: 2.0}
#|     truck: {min_length_m: 2.0, max_length_m: 20.0, max_width_m: 3.2, min_height_m: 2.8, max_height_m: 4.6, typical_length_m: 10.0, typical_width_m: 2.5}
#|     score_points_scale: 25.0      # score points factor 1 - exp(-n / scale) [points]
#|     score_half_range_m: 80.0      # score range factor 1 / (1 + (r / half)^2) [m]
#|     unknown_class_score_factor: 0.5   # scale of the score of unknown-class boxes, [0, 1]
#|     sigma_base_m: 0.05            # position sigma = base + per_range * range (+ half the expansion shift) [m]
#|     sigma_radial_per_range: 0.002 # radial growth per metre of range [m/m]
#|     sigma_tangential_per_range: 0.004   # tangential growth per metre of range [m/m]
#|     sigma_z_m: 0.1                # vertical sigma [m]
#|   keep_unknown: true       # emit boxes whose class is unknown
#|   max_overlap_of_smaller: 0.5   # a box this much inside the box of a cluster with more points is dropped; 1 = off
#|   seam_gap: 20ms           # a cluster with a longer gap in its firing times lies on the rotation seam: only its larger side is fitted; 0 = off
#|   seam_twin_speed_mps: 40.0     # two seam boxes closer than half the longer + this x their capture gap are one: the smaller goes [m/s]; 0 = off
#|   min_score: 0.0           # boxes below this score are dropped, [0, 1]
#| record:                    # raw sensor streams -> rosbag2 bag, from the drivers (off without a directory)
#|   directory: ""            # bag directory (must not exist or be empty); "" = no recording
#|   topic_prefix: ""         # ROS namespace; "" = /<agent.id> (topics .../velodyne_packets, .../gnss/raw, .../can/frames)
#|   max_bag_size_mib: 0      # start a new .db3 at this size [MiB]; 0 = never
#|   max_bag_duration: 0s     # start a new .db3 after this much receive time; 0 = never
#|   commit_interval: 200ms   # commit period: a crash loses at most this much
#+ camera:                    # on when present: JPEG frames on topics.camera_image, recorded with record: (not used by detection)
#+   source: /dev/video0      # V4L2 device ("/dev/videoN" or "N") or a video file relative to source.data_dir
#+   frame_id: camera_front   # header.frame_id; the recorded topic is /<id>/<frame_id>/image_raw/compressed
#+   width: 0                 # requested width [px]; 0 = device default
#+   height: 0                # requested height [px]; 0 = device default
#+   fps: 0.0                 # requested rate [Hz]; 0 = device default
#+   fourcc: ""               # requested V4L2 pixel format, e.g. MJPG; "" = default
#+   stamp_source: sensor_else_receive   # receive | sensor | sensor_else_receive: which stamp the images carry
#+   file_start_ns: 0         # video file: epoch time of its first frame [ns]; 0 = when the file was opened
#+   file_realtime: false     # video file: pace it at its own frame rate (else as fast as read)
#+   jpeg: true               # compress frames for publishing
#+   jpeg_quality: 90         # 1..100
#+   record_path: ""          # also record the frames to this video (MJPG .avi); "" = no
#+   record_fourcc: MJPG      # codec of record_path
#+   record_fps: 0.0          # [Hz] of record_path; 0 = the capture rate, else 30
#| fault:                     # injected faults for robustness runs (off by default)
#|   pose_noise_m: 0.0        # Gaussian error (sigma) of each frame's sensor pose, x and y [m]
#|   pose_noise_deg: 0.0      # ... and of its yaw [deg]
#|   extra_latency: 0s        # added to each frame's receive stamp (a slow link, as a data-clock server sees it)
#|   seed: 1                  # of the pose noise
#| topics:                    # topic names
#|   detections: cooptraj/detections
#|   ego_state: cooptraj/ego_state
#|   vehicle_state: cooptraj/vehicle_state
#|   agent_status: cooptraj/agent_status
#|   camera_image: cooptraj/camera/image
#| qos:                       # QoS profile per topic: sensor_stream | reliable | reliable_keep_all
#|   detections: reliable
#|   ego_state: reliable
#|   vehicle_state: reliable
#|   agent_status: reliable
#|   camera_image: sensor_stream
#| metrics:
#|   port: 0                  # GET /healthz and /metrics (Prometheus text) on http://address:port; 0 = off
#|   address: 127.0.0.1       # interface to listen on; 0.0.0.0 = every interface
# ---- both sources ----
status_period: 1s           # AgentStatus heartbeat period
wait_for_subscribers: 5s    # wait this long for a detections reader before starting
linger: 1s                  # keep the writers alive this long after the last frame
log:
  level: info               # trace | debug | info | warn | error | critical | off
  console: true             # log lines on stderr
  file: ""                  # also append to this file; "" = none
  flush_level: warn         # flush at once from this level up
