# Vertical slice: the fusion server on Fast DDS, loopback only.
dds:
  vendor: fastdds
  domain_id: 42
  config_file: ../../dds/fastdds_profiles.xml
  fastdds_participant_profile: cooptraj_participant_loopback
output: {directory: out/demo}
run: {exit_when_idle: 2s, duration: 120s}
engine:
  reference_agent: cav1   # headway and closest distances relative to CAV1 (the paper's reference CAV)
