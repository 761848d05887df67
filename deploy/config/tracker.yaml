# Multi-object tracker of the fusion server (fusion_server/lib/tracking),
# defaults for freeway use: fused map-frame boxes from CAVs / RSUs at 10 Hz.
# Every key is optional; the values below are the built-in defaults.
# Units are in the key names ([m], [rad], [m/s]); durations take a unit.
tracker:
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
  # While a track is unseen its score halves every coast_score_half_life (the
  # score says how sure the track is now; a coasting track's box is a
  # prediction); 0s = it keeps its last value. KITTI (track-kitti, 200ms):
  # sAMOTA +0.4 / +0.5 on both folds of the dev sequences.
  coast_score_half_life: 0s
