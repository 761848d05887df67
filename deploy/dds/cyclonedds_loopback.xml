<?xml version="1.0" encoding="UTF-8"?>
<!-- CoopTraj Cyclone DDS configuration for one host (the demo): 127.0.0.1
     only, unicast discovery on the well-known RTPS ports, no multicast.
     Interoperates with Fast DDS profile cooptraj_participant_loopback. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
