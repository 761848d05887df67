# Vertical slice: CAV2 publishes over Cyclone DDS on loopback (interop with the Fast DDS server).
agent: {id: cav2, kind: cav, lidar_frame_id: lidar_top, lidar_mount: {x: 1.0, z: 1.8}}
dds:
  vendor: cyclonedds
  domain_id: 42
  config_file: ../../dds/cyclonedds_loopback.xml
source: {path: cav2.csv, speed: 1.0}
