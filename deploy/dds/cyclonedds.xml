<?xml version="1.0" encoding="UTF-8"?>
<!-- CoopTraj Cyclone DDS configuration for deployments: every interface,
     multicast discovery. Endpoint QoS comes from CoopTraj's QoS table
     (common/dds), the same values as deploy/dds/fastdds_profiles.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface autodetermine="true"/></Interfaces>
      <AllowMulticast>default</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
