# fusion_server configuration (every key; defaults shown where a key is optional).
id: server
dds:
  vendor: fastdds           # fastdds | cyclonedds
  domain_id: 0
  config_file: ../dds/fastdds_profiles.xml
  fastdds_participant_profile: cooptraj_participant
map_frame:
  kind: utm
  origin: {latitude_deg: 34.0689, longitude_deg: -118.4452, altitude_m: 0.0}
  utm_zone: 0
agents:
  stale_after: 1s           # an agent silent this long is stale
output:
  directory: out            # relative to the working directory
run:
  duration: 0s              # 0 = until SIGINT/SIGTERM
  exit_when_idle: 0s        # stop when every agent is gone and nothing came for this long; 0 = never
  queue_capacity: 1000      # samples buffered per topic
  conversion_threads: 2     # per-agent conversion (projection, motion to the fusion instant) in parallel
log:
  level: info
