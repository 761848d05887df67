# The fusion server of the simulated drive (cooptraj-sim default scenario):
# Fast DDS on loopback, the simulator's map frame and Lanelet2 map, the data
# clock (the agents replay recorded stamps). Used by ./run demo:
#   build/bin/fusion_server run -c deploy/config/sim_server.yaml --set world.map=$PWD/out/demo/sim/map.osm
id: server
dds:
  vendor: fastdds
  domain_id: 42
  config_file: ../dds/fastdds_profiles.xml
  fastdds_participant_profile: cooptraj_participant_loopback
map_frame:
  kind: local_enu           # the simulator's map frame (manifest.yaml map_frame)
  origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 100.0}
world:
  map: ../../out/demo/sim/map.osm   # the simulator's map (override with --set world.map=...)
agents:
  stale_after: 2s
engine:
  reference_agent: cav1     # headway and closest distances relative to CAV1 (the paper's reference CAV)
  pipeline:
    sync:
      # A LiDAR frame is stamped at the start of its rotation and complete 100 ms later: a 200 ms budget
      # keeps every frame in time and puts the fusion instants on the 10 Hz grid of the ground truth.
      latency_budget: 200ms
      max_frame_age: 400ms
      # Arrival - capture includes the 100 ms rotation: flag offsets beyond 250 ms.
      clock: {max_abs_offset: 250ms, jump_threshold: 150ms}
  tracker:
    # Freeway traffic has 8-12 m trucks whose partial views from different agents give boxes up to ~6 m
    # apart: no new track within 6 m of a track updated in the same tick (default 3 m). On the default
    # scenario: MOTA 0.567 -> 0.627, ID switches 36 -> 26.
    birth_exclusion_m: 6.0
    # A track unseen for 0.3 s is dropped (default 1 s): coasted freeway tracks drift metres off, and
    # post-processing joins the pieces. Batch of the default drive, seeds 1 / 2: MOTA 0.880 / 0.869 with
    # 0.5 s, 0.898 / 0.872 with 0.3 s (0.2 s: 0.877 / 0.873; 0.8 s: 0.860 / 0.871).
    max_coast: 300ms
    # Association gate 4 m (default 3 m): partial views move a box's centre by metres between frames.
    # Batch of the default drive, seeds 1 / 2: MOTA 0.705 -> 0.730 / 0.732 -> 0.744 (5 m: 0.724 / 0.726).
    max_distance_m: 4.0
    # A new track's velocity is unknown: 0 with 20 m/s standard deviation (default 10) lets freeway
    # speeds (25-30 m/s) in after two hits. Seeds 1 / 2: MOTA 0.876 -> 0.880 / 0.867 -> 0.869.
    initial_velocity_std_mps: 20.0
output:
  directory: ../../out/demo  # relative to this file, like every path here (override with --set output.directory=...)
run:
  clock: data               # ticks follow the agents' stamps (recorded drive replayed at any speed)
  exit_when_idle: 3s        # stop when every agent is gone
  conversion_threads: 2
log:
  level: info
