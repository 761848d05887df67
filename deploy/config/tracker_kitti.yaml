# fusion_server track-kitti: the tracker tuned for the KITTI tracking benchmark
# (AB3DMOT PointRCNN Car detections, 10 Hz, boxes converted to the moving ego
# vehicle's Velodyne frame; no ego-motion compensation, as KITTI gives no poses
# with these files).
#   fusion_server track-kitti --detections DIR --out DIR --config deploy/config/tracker_kitti.yaml
# Without --config the same values are built in (tracking::kitti::tuned_tracker_config
# and the kitti section's defaults; test_tracking and test_cmd_track_kitti check
# this file against them). Every key is optional; keys not listed keep the
# server defaults documented in deploy/config/tracker.yaml.
# Tuned on the 10 development sequences in ../shared/data/kitti_tracking by
# sweeping one knob at a time, kept only when both folds (A = 0000 0003 0009
# 0017 0020, B = 0002 0004 0005 0007 0011) gain; every value sits on a plateau.
tracker:
  motion_model: cv                # ca and ctrv scored within 0.2 sAMOTA
  association_cost: euclidean     # the paper's centre distance; iou_3d / mahalanobis within 0.2
  association_solver: hungarian
  max_distance_m: 3.0             # gate [m]: 2.5-4 equal; 2 loses new tracks of fast relative motion
  position_std_m: 0.15            # PointRCNN centres are accurate: trust them (better MOTP)
  process_noise:
    acceleration: 16.0            # relative motion includes the ego vehicle's [m^2/s^3]
  min_hits_to_confirm: 3
  startup_confirm_batches: 3      # objects present at the start are reported at once
  vehicle_min_speed_mps: 0.0      # off: velocities are relative to the moving ego (sAMOTA 90.12 with 8 m/s)
  road_vehicle_min_speed_mps: 0.0 # off, likewise
  max_coast: 500ms                # bridge detector misses, keep the id
  max_tentative_coast: 200ms
  birth_exclusion_m: 0.0          # off: one detector, no duplicate boxes from several agents
  birth_exclusion_box_m: 0.0
  duplicate_distance_m: 0.0       # off: one detector
  resolve_heading_with_velocity: false  # velocities are relative to the moving ego vehicle
  score_smoothing: 1.0            # track score = latest detection probability (the evaluator averages per track)
  coast_score_half_life: 200ms    # an unseen track's score halves every 200 ms (100 ms-1 s within 0.1 sAMOTA)

kitti:
  frame_period: 100ms         # KITTI frame spacing
  score_is_logit: true        # PointRCNN scores are logits: the logistic function maps them to [0, 1]
  report_coasting: true       # also write confirmed tracks missed by the detector in this frame ...
  report_coasting_max: 500ms  # ... as long as they live (2D box = 3D box projected with P2, clipped;
                              # their score decays, see coast_score_half_life)
  image_width_px: 1242        # image 2 size for clipping projected boxes [px]
  image_height_px: 375
  min_visible_fraction: 0.5   # a projected box less inside the image than this is not written
  # Tentative tracks are written too, at half their score: a track not yet
  # confirmed is less sure than its box. Low, the rows drop out at the high
  # thresholds of the sAMOTA sweep and add recall at the low ones (sAMOTA is
  # the mean over recall levels, a level the tracker never reaches counts 0).
  # Scale 0.3-0.7 within 0.05 sAMOTA; not written: -2.1 on both folds.
  report_tentative: true
  tentative_score_scale: 0.5
