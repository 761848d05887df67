<?xml version="1.0" encoding="UTF-8"?>
<!-- CoopTraj Fast DDS profiles for deployments (trunk PCs, RSUs, server).
     Participant profiles:
       cooptraj_participant           - every interface, UDPv4 multicast discovery + shared memory (same host)
       cooptraj_participant_udp       - every interface, UDPv4 multicast discovery, no shared memory
                                        (everything over the network, e.g. programs in containers)
       (no multicast on the network: fastdds_unicast_peers.xml, unicast initial peers)
       cooptraj_participant_loopback  - one host only: UDPv4 on 127.0.0.1, unicast discovery
     Endpoint profiles cooptraj_<qos profile>_{writer,reader} override the built-in
     QoS table (common/dds: sensor_stream = best effort keep-last 10,
     reliable = reliable keep-last 100; reliable_keep_all = reliable keep-all,
     500 samples, writes block up to 1 s, heartbeats every 10 ms (acks come
     back quickly, so a full history drains fast); automatic liveliness, 2 s lease;
     heartbeats every 200 ms so lost fragments are repaired quickly). Writers
     publish synchronously: an asynchronous writer's sender thread puts a
     heartbeat between the fragments of a large sample, and a Cyclone DDS reader
     that takes it as its first heartbeat drops that sample.
     The loopback transport asks for 4 MiB socket buffers (capped by
     net.core.rmem_max / wmem_max, see deploy/systemd/99-cooptraj-sysctl.conf):
     with the 208 KiB default, a burst overflows the receiver's socket and
     reliable delivery crawls through repairs (keep-all recording of 50 k small
     samples: 3 k -> 33 k samples/s). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- UDP datagrams of at most 16 KiB: large samples (camera frames) then go
         as several DATA_FRAGs that Cyclone DDS readers reassemble reliably;
         with Fast DDS's default of ~64 KiB, Fast DDS -> Cyclone delivery of
         fragmented reliable samples stalled in our interop tests. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>cooptraj_udp</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>16384</maxMessageSize>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>cooptraj_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>cooptraj_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <maxMessageSize>16384</maxMessageSize>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="cooptraj_participant">
      <rtps>
        <name>cooptraj</name>
        <userTransports>
          <transport_id>cooptraj_udp</transport_id>
          <transport_id>cooptraj_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="cooptraj_participant_udp">
      <rtps>
        <name>cooptraj</name>
        <userTransports><transport_id>cooptraj_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="cooptraj_participant_loopback">
      <rtps>
        <name>cooptraj</name>
        <userTransports><transport_id>cooptraj_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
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

    <data_writer profile_name="cooptraj_sensor_stream_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>2</sec></lease_duration>
          <announcement_period><nanosec>666666666</nanosec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>200000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="cooptraj_sensor_stream_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>2</sec></lease_duration></liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <data_writer profile_name="cooptraj_reliable_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>2</sec></lease_duration>
          <announcement_period><nanosec>666666666</nanosec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>200000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="cooptraj_reliable_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>2</sec></lease_duration></liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="cooptraj_reliable_keep_all_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>500</max_samples><max_samples_per_instance>500</max_samples_per_instance>
          <allocated_samples>100</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>1</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>2</sec></lease_duration>
          <announcement_period><nanosec>666666666</nanosec></announcement_period></liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="cooptraj_reliable_keep_all_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>500</max_samples><max_samples_per_instance>500</max_samples_per_instance>
          <allocated_samples>100</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>2</sec></lease_duration></liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
