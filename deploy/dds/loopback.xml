<?xml version="1.0" encoding="UTF-8" ?>
<!--
  SAEGT Fast DDS 2.9 profiles: loopback only (the default, and what every test uses).
  - UDPv4 pinned to 127.0.0.1 by the interface whitelist, plus shared memory; builtin transports
    off, so Fast DDS opens no socket on any other interface and sends no multicast.
  - Samples go over UDP too: the defaultUnicastLocatorList below is the only locator announced
    for them. Without it they would go through shared memory (the 8 + 4 fleet's lockstep: about
    296 ticks/s insecure against 185-227), but the fault tests did not hold up that way (measured
    2026-12-24): a scout stopped with SIGSTOP loses what was sent to it meanwhile, so on SIGCONT
    its simulator lease had lapsed and it stopped (4 of 4 runs); and under ctest -j2 a restarted
    rover's events and a secure Foxglove session each failed once, causes not found
    (docs/limits.md, "Lockstep cost").
  - Unicast discovery through 127.0.0.1; participant lease 20 s, announced every 500 ms (a new participant is announced to at once, and its first five announcements come 50 ms apart; every 100 ms, announcements were about 40 % of all datagrams of a 13-participant fleet, docs/limits.md). Loss of a process is noticed by the writers' 1 s
    liveliness lease, not by this lease; a long lease keeps a briefly frozen or cut-off
    participant matched on both sides. Fast DDS 2.9.1 does not recover when only one side has
    dropped the other (a process frozen for about one lease: its peers drop it, it keeps them);
    the endpoints never match again (docs/reliability.md).
  - Endpoint profiles by role; code only names them (services/transport/topics.hpp).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>saegt_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>saegt_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="saegt_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>saegt_shm</transport_id>
          <transport_id>saegt_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>20</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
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

    <!-- Certificates (SafeRegion, MissionGoal): a late joiner gets the latest one at once. The
         scout's liveliness lease lets the rover notice a dead scout within 1 s: MANUAL_BY_TOPIC,
         asserted per writer by the process every 100 ms (Fast DDS 2.9.1 lets any live participant
         keep every AUTOMATIC writer alive; docs/reliability.md). -->
    <data_writer profile_name="certificate_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <initialHeartbeatDelay><sec>0</sec><nanosec>1000000</nanosec></initialHeartbeatDelay>
        <nackResponseDelay><sec>0</sec><nanosec>1000000</nanosec></nackResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <!-- Readers keep 8 samples per writer instance: a sample from another participant that
         arrives between a genuine certificate and the receiver's take() cannot push the
         genuine one out (every sample is verified; refused ones are dropped). -->
    <data_reader profile_name="certificate_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
      </qos>
      <times>
        <initialAcknackDelay><sec>0</sec><nanosec>1000000</nanosec></initialAcknackDelay>
        <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Lockstep streams (AgentState, Measurement, VelocityCommand) and everything else: reliable,
         the latest few samples kept for late joiners. -->
    <data_writer profile_name="stream_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <initialHeartbeatDelay><sec>0</sec><nanosec>1000000</nanosec></initialHeartbeatDelay>
        <nackResponseDelay><sec>0</sec><nanosec>1000000</nanosec></nackResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="stream_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
      </qos>
      <times>
        <initialAcknackDelay><sec>0</sec><nanosec>1000000</nanosec></initialAcknackDelay>
        <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Events: every one matters, so a deeper history. -->
    <data_writer profile_name="event_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="event_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- Recorders and gateways (saegt-gs record / serve): deep enough that a recorder taking
         every 50 ms loses nothing of a lockstep mission (writers keep at most 64 per instance,
         so a reader that keeps up with its take() never drops). Any writer QoS of ours matches. -->
    <data_reader profile_name="record_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4096</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <times>
        <initialAcknackDelay><sec>0</sec><nanosec>1000000</nanosec></initialAcknackDelay>
        <heartbeatResponseDelay><sec>0</sec><nanosec>1000000</nanosec></heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
