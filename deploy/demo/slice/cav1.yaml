# Vertical slice: CAV1 publishes over Fast DDS on loopback.
agent: {id: cav1, kind: cav, lidar_frame_id: lidar_top, lidar_mount: {x: 1.0, z: 1.8}}
dds:
  vendor: fastdds
  domain_id: 42
  config_file: ../../dds/fastdds_profiles.xml
  fastdds_participant_profile: cooptraj_participant_loopback
source: {path: cav1.csv, speed: 1.0}
