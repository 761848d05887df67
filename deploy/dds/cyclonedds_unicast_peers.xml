<?xml version="1.0" encoding="UTF-8"?>
<!-- CoopTraj Cyclone DDS configuration for networks without multicast: discovery through unicast
     peers only. Edit LOCAL_ADDRESS (this machine's address on the CoopTraj network) and PEER_ADDRESS
     (the machine to discover; add a <Peer> per machine). Use with
       dds: {vendor: cyclonedds, config_file: /usr/share/cooptraj/dds/cyclonedds_unicast_peers.xml} -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface address="LOCAL_ADDRESS"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <Peers><Peer address="PEER_ADDRESS"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
