<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback-only Fast DDS participant for tests: UDPv4 on 127.0.0.1, unicast
     discovery on the well-known ports (lo has no multicast here), short
     participant lease so that lost-agent tests finish quickly. No endpoint
     profiles: endpoints use CoopTraj's built-in QoS table. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!-- Writer and reader of one test process talk over loopback UDP like
       separate processes do; Fast DDS 2.9's intra-process shortcut lost every
       sample of a reliable writer now and then (about 1 test in 250). -->
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>cooptraj_test_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>100</maxInitialPeersRange>
        <maxMessageSize>16384</maxMessageSize>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="cooptraj_test_loopback">
      <rtps>
        <name>cooptraj_test</name>
        <userTransports><transport_id>cooptraj_test_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
