# fusion_server configuration: every key, each at its built-in default unless marked "(not the default)".
# A test (ctest DeployConfig.FusionServerYamlListsEveryKeyAtItsDefault) fails when a key is missing,
# unknown or differs from the code's default. Paths are relative to this file; durations take a unit
# (500ms, 2s, 1min). Only dds is required.
id: server                  # this server's name in logs and its AgentStatus
dds:
  vendor: fastdds           # fastdds | cyclonedds
  domain_id: 0              # DDS domain, 0..232
  config_file: ../dds/fastdds_profiles.xml   # vendor XML profiles (not the default: "" = the vendor's defaults)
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
map_frame:
  kind: utm                 # utm (the paper's map frame, origin's UTM coordinates subtracted) | local_enu
  origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 0}   # map origin [deg, deg, m]
  utm_zone: 0               # 0 = the origin's standard zone, else 1..60
agents:
  stale_after: 1s           # an agent silent this long is stale
engine:
  reference_agent: ""       # the paper's reference CAV: distance_sv and closest distances from it; "" = none
  max_reference_age: 500ms  # the reference CAV's latest ego state is extrapolated at most this far
  rows:
    drop_off_road: true     # drop tracks the map says are off the road (false: keep them, flagged)
    confirmed_only: true    # rows of confirmed (and coasting) tracks only
    person_road_margin_m: 4.0  # a pedestrian / cyclist track off the road but this near it (a sidewalk) is kept, flagged off_road; 0 = like vehicles
    heading_from_lane_below_mps: 2.0  # a slower track pointing against its lane is written along it; 0 = off
  pipeline:
    reference_agent: ""     # agent whose LiDAR frame the tick's T_map_reference reports; "" = none
    sync:
      period: 100ms         # fusion cadence (10 Hz), > 0
      latency_budget: 150ms # fusion instant = tick - this; frames arriving within it are in time, >= 0
      max_frame_age: 300ms  # horizon before the fusion instant; older frames expire, > 0
      max_future: 50ms      # a capture stamp may lead its arrival by at most this (else future_stamp), >= 0
      max_buffered_frames_per_agent: 32   # buffered frames per agent; the oldest is dropped beyond it
      max_agents: 4096      # frames of further agents are rejected
      clock:                # per-agent clock-offset estimate (arrival - capture)
        window: 31          # samples in the median window
        min_samples: 3      # samples before any sample is judged
        max_abs_offset: 150ms   # |median| above this flags the agent's clock "suspicious", > 0
        jump_threshold: 100ms   # a sample this far from the median is off, > 0
        jump_confirm_samples: 5 # consecutive, mutually consistent off samples that confirm a clock jump
    projection:             # sanity checks of boxes and poses on the way into the map frame
      min_box_size: 0.05    # each of length, width, height at least this [m]
      max_box_length: 30    # [m]
      max_box_width: 6      # [m]
      max_box_height: 6     # [m]
      max_range: 300        # box centre distance from its LiDAR at most this [m]
      map_center: [0, 0]    # centre of the area sensor poses must lie in, map x / y [m]
      max_map_radius: 50000 # horizontal radius of that area [m]
      max_agent_speed: 90   # a sensor pose moving faster between frames is a jump [m/s]
    motion:                 # boxes moved from their capture time to the fusion instant
      compensate: true      # with the tracks' velocities (false: boxes stay at their capture time)
      track_gate: 2.5       # largest distance box - track at capture time for a velocity hint [m]
      max_track_speed: 70   # hints faster than this are ignored [m/s]
    fusion:                 # late fusion of different agents' boxes
      iou_threshold: 0.2    # boxes overlapping more than this are one object, in [0, 1)
      iou: bev              # bev (bird's eye view) | 3d
      merge: keep_higher_confidence   # keep_higher_confidence | covariance_weighted
      require_same_class: false       # fuse only boxes whose classes agree
      grid_cell: 4          # spatial index cell size [m]
      default_position_sigma: 0.5     # covariance_weighted: sigma of a box without a usable covariance [m]
      candidate_search: grid          # grid | all_pairs (the reference for tests and benchmarks)
    ego_check:              # frame poses against the agents' EgoState
      map_utm_offset: ~     # UTM [easting, northing, altitude] of the map origin [m]; ~ = check off
      max_pose_disagreement: 15   # horizontal pose vs EgoState disagreement that rejects a frame [m]
      max_ego_gap: 500ms    # the nearest EgoState must be this close to the capture time, > 0
  tracker:                  # the tracker, as in tracker.yaml (which explains each choice)
    # Motion model of the Kalman filter: cv (constant velocity), ca (constant
    # acceleration) or ctrv (constant turn rate and velocity / coordinated turn).
    motion_model: cv
    # Process noise, continuous white-noise spectral densities.
    process_noise:
      acceleration: 4.0            # planar acceleration noise (cv, ctrv) [m^2/s^3]
      jerk: 4.0                    # planar jerk noise (ca) [m^2/s^5]
      vertical_acceleration: 0.25  # z acceleration noise [m^2/s^3]
      yaw: 0.05                    # heading random walk (cv, ca) [rad^2/s]
      yaw_acceleration: 0.5        # yaw-rate change (ctrv) [rad^2/s^3]
      dimension: 0.01              # length / width / height random walk (size smoothing) [m^2/s]
    # Measurement noise (standard deviations), used when a detection has no covariance.
    position_std_m: 0.3
    vertical_std_m: 0.2
    yaw_std_rad: 0.2
    dimension_std_m: 0.3
    # Initial uncertainty of what a first detection does not measure.
    initial_velocity_std_mps: 10.0
    initial_acceleration_std_mps2: 3.0
    initial_yaw_rate_std_rps: 0.5
    # Association (Hungarian, per gated component): euclidean (paper: distance
    # between predicted and detected centres), mahalanobis (squared, position
    # innovation), iou_3d or iou_bev (cost 1 - IoU).
    association_cost: euclidean
    association_solver: hungarian  # hungarian (optimal, paper) or greedy (cheapest pair first)
    euclidean_bev: false        # true: distance in x, y only
    max_distance_m: 3.0         # euclidean gate
    max_mahalanobis_sq: 11.34   # mahalanobis gate (chi^2, 3 dof, 99 %)
    min_iou: 0.05               # IoU gate
    # Kinematic gate (any cost): a track moving like a vehicle (vehicle_min_speed_mps)
    # takes no box farther across its direction of travel than lateral_gate_m plus
    # lateral_gate_speed_mps x the time since its last box: no vehicle moves a lane
    # sideways in 0.1 s, a partial view moves the centre by half a width at most.
    # 15 development drives (seeds 1-5, three variants): ID switches per minute
    # 4.1 -> 2.3 / 2.6 / 2.6 / 3.1 with 1.0 / 1.5 / 2.0 / 3.0 m (with the linking of
    # this round: 2.1 at 1.5 and at 2.5 m). 2.5 m: the neighbour lane is >= 3.5 m
    # away, and an agent with a poor pose (demo --robustness: 0.5 m / 1 deg noise)
    # still has its boxes taken (fused MOTA 0.829 with 1.5 m, 0.877 with 2.5 m). 0 = off.
    lateral_gate_m: 2.5
    lateral_gate_speed_mps: 2.0  # [m/s] a lane change's lateral speed
    gate_by_class: true         # only same classes associate (unknown matches any class)
    # ... but car and truck do (far away a vehicle's class flips with the rings
    # that hit it); a track's class is the one most of its boxes had. Default
    # drive, batch, seed 5: MOTA 0.874 -> 0.908.
    vehicle_classes_compatible: true
    # ... and a track moving like a vehicle (vehicle_min_speed_mps) takes boxes of
    # any class: a person or bicycle does not move like that, a fragment of an
    # occluded vehicle (classed pedestrian by its size) does. Seeds 1-5, post-
    # processed: ID switches 8/3/7/1/12 -> 6/2/7/0/10, mean MOTA 0.943 -> 0.947.
    fragments_of_fast_tracks: true
    # Partial views: a detection that knows its sensor (the fusion server's do)
    # and is shorter / narrower than the track is the faces towards its sensor
    # on a box of the track's size: its centre moves away from the sensor, its
    # size is no measurement. A track faster than vehicle_min_speed_mps (0 = off)
    # is at least vehicle_min_length_m x vehicle_min_width_m (a car seen only
    # from behind is still a car's length). Default drive, batch, seeds 1 / 2:
    # MOTA 0.730 -> 0.755 / 0.744 -> 0.773 (this alone, before the face handling below).
    anchor_partial_views: true
    vehicle_min_speed_mps: 8.0
    # ... or faster than road_vehicle_min_speed_mps (0 = off) when most of its boxes
    # were cars or trucks: the class tells it from a person, the speed has only to
    # make the direction of travel trustworthy and stay above a walk. City traffic
    # turns and queues at 2-8 m/s.
    road_vehicle_min_speed_mps: 3.0
    vehicle_min_length_m: 4.0
    vehicle_min_width_m: 1.6
    # ... and at most this wide (0 = no cap): a wider state comes from a view
    # taken in the wrong axes and, with partial views anchored, would never
    # shrink and would hold the centre off by half the excess. Default drive,
    # batch, seeds 1 / 2 / 3: position RMSE 0.537 -> 0.517 / 0.646 -> 0.516 /
    # 0.742 -> 0.598 m.
    vehicle_max_width_m: 3.0
    car_max_width_m: 2.2        # tracks of class car
    # A box whose length runs across the track is a face (rear / front) up to
    # this length, taken in the track's axes; a longer one is a partial view the
    # detector grew along the wrong axis: its faces towards the sensor are used
    # on a box of the track's size (seed 1: RMSE 0.517 -> 0.280 m, MOTA 0.897 -> 0.928).
    max_face_width_m: 3.0
    # Measured and grown extents: a detection that says what its returns spanned
    # (visible_length / visible_width, the edge agent's do) and is longer was
    # grown away from its sensor to its class's typical size. Only the visible
    # faces are measured; a grown extent longer than the track's counts as a weak
    # measurement (grown_dimension_std_m; 0 = not at all), a shorter one not.
    # A box measured at least truck_min_width_m wide (passenger cars <= ~2.1 m,
    # trucks and buses 2.5-2.6 m) votes truck; a truck of which less than 0.8 of
    # truck_typical_length_m was ever measured takes that length as a weak
    # measurement (a rear seen from behind says nothing of its length). 15
    # development drives (seeds 1-10, dense 1-5), post-processed: MOTA mean / worst
    # 0.921 / 0.856 -> 0.934 / 0.898 (meeting 0.90: 10 -> 14 of 15), HOTA 0.860 ->
    # 0.865, ID switches 2.1 -> 1.9 per minute, RMSE worst 0.330 -> 0.317 m (mean 0.253 -> 0.257 m).
    grown_dimension_std_m: 0.7
    truck_min_width_m: 2.3
    truck_typical_length_m: 10.0
    # Detections: scores below min_detection_score are ignored (counted); an
    # unmatched detection starts a track only from min_birth_score. Boxes with a
    # side above max_dimension_m or a coordinate beyond max_abs_coordinate_m are
    # rejected (counted), as are NaN / infinite ones.
    min_detection_score: 0.0
    min_birth_score: 0.0
    birth_exclusion_m: 3.0   # no track is born within this distance of a track updated in the same batch (duplicate boxes of one object) [m]; 0 = off
    birth_exclusion_box_m: 1.0  # ... nor within this of such a track's box (a box of a truck's far end) [m]; 0 = off (seed 1: FP 178 -> 25)
    # Two confirmed tracks within duplicate_distance_m of each other, moving alike
    # (velocity difference <= duplicate_speed_mps), for duplicate_batches batches
    # in a row are one object (two agents' boxes the late fusion could not merge):
    # the younger id goes, the older keeps the state that saw the latest box.
    # 0 = off. Default drive, ROI 120 m, seeds 1-5: mean MOTA 0.930 -> 0.939.
    duplicate_distance_m: 2.0
    duplicate_speed_mps: 2.0
    duplicate_batches: 3
    max_dimension_m: 40.0
    max_abs_coordinate_m: 1000000.0
    # Track management: tentative until min_hits_to_confirm hits, then
    # confirmed; coasting while unseen; deleted when unseen longer than
    # max_coast (confirmed) or max_tentative_coast (tentative). Tracks updated
    # in the first startup_confirm_batches batches confirm at once.
    min_hits_to_confirm: 3
    startup_confirm_batches: 0
    max_coast: 1s
    max_tentative_coast: 0s
    # Heading: a box's heading is ambiguous by 180 deg; above this speed the
    # heading is turned to agree with the direction of travel.
    resolve_heading_with_velocity: true
    heading_flip_min_speed_mps: 2.0
    # Track score = EMA of detection scores; weight of the newest, (0, 1].
    score_smoothing: 0.5
    coast_score_half_life: 0s  # an unseen track's score halves every this long; 0s = kept
world:
  map: ""                   # Lanelet2 OSM (.osm) or OpenDRIVE (.xodr) map; "" = none (no lanelet / lane / Frenet columns, no off-road filter)
  lenient: false            # OSM: load what is valid of a damaged map, listing the problems
  map_placement: auto       # OpenDRIVE: georeference (file's geoReference -> lat/lon -> map_frame) | origin (the file's x/y are map x/y) | auto (georeference when the file has one)
  chord_tolerance: 0.02     # OpenDRIVE: largest distance of a lane border from its lanelet bound [m]
output:
  directory: out            # folder of the tables; as the default it is relative to the working directory, written here to this file's folder
  tracks_csv: true          # tracks.csv: the paper's output table
  tracks_jsonl: true        # tracks.jsonl: the same rows as JSON lines
  detections_csv: true      # detections.csv: every received box in the map frame
  publish_tracks: true      # TrackArray on cooptraj/tracks
  rotate_bytes: 0           # start a new part of each file at this size [bytes]; 0 = never
  rotate_age: 0s            # start a new part after this much data time; 0 = never
viz:
  port: 0                   # live view: Foxglove WebSocket (ws://address:port) and a browser page (http://address:port/); 0 = off
  address: 127.0.0.1        # interface to listen on; 0.0.0.0 = every interface
metrics:
  port: 0                   # GET /healthz and /metrics (Prometheus text) on http://address:port; 0 = off
  address: 127.0.0.1        # interface to listen on; 0.0.0.0 = every interface
qos:                        # DDS QoS profile per endpoint: sensor_stream | reliable | reliable_keep_all
  detections: reliable      # reader of cooptraj/detections (a reliable reader does not match a sensor_stream writer)
  ego_state: reliable       # reader of cooptraj/ego_state
  agent_status: reliable    # reader of cooptraj/agent_status, and the server's own status writer
  tracks: reliable          # writer of cooptraj/tracks
run:
  clock: live               # live: ticks on this machine's clock | data: on the agents' receive stamps (replays)
  duration: 0s              # stop after this long; 0 = until SIGINT/SIGTERM
  exit_when_idle: 0s        # stop when every agent is gone and nothing came for this long; 0 = never
  queue_capacity: 1000      # samples buffered per stage before the oldest is dropped (counted), 1..1000000
  status_period: 1s         # the server's AgentStatus and per-agent rejection log period
  conversion_threads: 2     # per-agent conversion (projection, motion) in parallel; 1 = on the engine thread
log:
  level: info               # trace | debug | info | warn | error | critical | off
  console: true             # log lines on stderr
  file: ""                  # also append to this file; "" = none
  flush_level: warn         # flush at once from this level up
