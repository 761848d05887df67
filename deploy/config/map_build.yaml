# Point-cloud map building (`fusion_server map build --map-config deploy/config/map_build.yaml`): every key at its
# built-in default (a test keeps them in step). The agent's own config (-c) says where the drive is and how its
# sensors are mounted; this file says how the map is built. Units in the key names; see the README's map build.
map_build:
  keyframe_distance_m: 5.0          # a keyframe every this much fused travel (the paper: 5 m)
  min_range_m: 3.0                  # nearer returns are the vehicle itself
  max_range_m: 80.0                 # farther returns are sparse and their angular error grows
  local_map_keyframes: 20           # NDT's target: the last this many keyframes
  finished_tile_distance_m: 150.0   # tiles farther from the vehicle are written and freed (>= max_range_m)
  max_match_correction_m: 1.5       # a match moving its guess further is a failure
  max_match_correction_deg: 3.0
  # Odometry noise of one matched scan, per axis: odometry_sigma_m + odometry_sigma_per_m * distance (measured:
  # scans matched to a map built on RTK poses differ from them by 0.16 m / 0.22 deg RMS on a simulated freeway).
  odometry_sigma_m: 0.05
  odometry_sigma_per_m: 0.04
  odometry_sigma_deg: 0.25
  matchless_sigma_m: 0.3            # one scan predicted by the motion model alone
  matchless_sigma_deg: 0.5
  gnss_roll_pitch_sigma_deg: 0.05   # a fix's attitude noise (the ego state carries its position covariance only)
  gnss_yaw_sigma_deg: 0.1
  min_position_sigma_m: 0.01        # floor under a fix's reported position sigma
  gnss_correlation_time_s: 10.0     # fixes closer than this hold about one fix's information (0 = white noise)
  # CAN wheel odometry (speed, yaw rate), fused with NDT along, across and in yaw.
  wheel_distance_sigma_fraction: 0.005  # of the distance (tyre radius: 0.2-1 %)
  wheel_lateral_sigma_m: 0.02           # a car does not slide sideways
  wheel_yaw_rate_sigma_deg_s: 0.1       # a CAN yaw-rate sensor's drift
  matcher:                          # PCL's NormalDistributionsTransform
    resolution_m: 1.0               # NDT cell edge
    step_size_m: 0.1
    epsilon: 0.01                   # convergence: smallest transformation change
    max_iterations: 30
    source_voxel_m: 1.0             # the scan, downsampled before matching
    target_voxel_m: 0.2             # the local map, downsampled (NDT needs >= 6 points per cell)
    min_source_points: 100          # fewer after downsampling: no match attempted
    coarse_resolution_m: 3.0        # without a motion measurement NDT aligns at this cell edge first
  filter:
    gate_false_alarm_rate: 0.0001   # chance that a good fix fails the chi-square gate (6 dof)
    reset_after_rejected_s: 5.0     # restart at the GNSS after rejecting every fix this long
  tiles:
    voxel_size_m: 0.1               # the map keeps one point (centroid, mean intensity) per voxel
    tile_size_x_m: 20.0             # Autoware x_resolution
    tile_size_y_m: 20.0             # Autoware y_resolution
  dynamic:
    box_margin_m: 0.3               # the detector's boxes grow by this on every side and on top
    below_bottom_m: 0.0             # points this far below a box's bottom go too (0: the ground under it stays)
  range_image:                      # the free-space check: each keyframe as a range image
    azimuth_resolution_deg: 0.4
    elevation_resolution_deg: 0.5
    margin_m: 0.5                   # a return this much beyond a voxel sees through it ...
    margin_fraction: 0.02           # ... plus this fraction of its range
    hit_tolerance_m: 0.3            # a return this close to a voxel hits it
  free_space:
    min_seen_through: 2             # seen through this often, and more often than hit: dropped (0 = off)
  ground_band_m: 0.3                # voxels this close above the body's ground plane are not asked
  max_scan_gap_s: 1.0               # scans further apart (or out of order) are a time jump: left out
