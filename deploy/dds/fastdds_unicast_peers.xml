<?xml version="1.0" encoding="UTF-8"?>
<!-- CoopTraj Fast DDS profile for networks without multicast (routed links, cloud VMs, some WLANs):
     discovery through unicast initial peers only. Edit the two addresses on each machine: LOCAL_ADDRESS
     = this machine's address on the CoopTraj network, PEER_ADDRESS = the address of the machine to
     discover (an agent names the server; the server names one agent per <locator>, or each agent names
     the server and the server learns the agents from them). Use with
       dds: {vendor: fastdds, config_file: /usr/share/cooptraj/dds/fastdds_unicast_peers.xml,
             fastdds_participant_profile: cooptraj_participant_unicast}
     Endpoint profiles (QoS) are those of fastdds_profiles.xml, built in. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>cooptraj_udp_unicast</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>LOCAL_ADDRESS</address></interfaceWhiteList>
        <maxMessageSize>16384</maxMessageSize>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="cooptraj_participant_unicast">
      <rtps>
        <name>cooptraj</name>
        <userTransports><transport_id>cooptraj_udp_unicast</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>LOCAL_ADDRESS</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>PEER_ADDRESS</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>LOCAL_ADDRESS</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
