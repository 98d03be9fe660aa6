<?xml version="1.0" encoding="UTF-8" ?>
<!--
  SAEGT Fast DDS 2.9 profiles for missions spread over several hosts (docs/multihost.md).
  - Discovery through a Fast DDS discovery server (`fast-discovery-server -i 0 -l IP -p 11811`):
    every participant is a CLIENT of the server below. Replace 192.0.2.10 with the server's
    address (or start the server there).
  - UDPv4 on the host's interfaces (restrict it with an interfaceWhiteList for production) plus
    shared memory between processes of one host; builtin transports off.
  - The endpoint profiles (QoS by role) are the same as in loopback.xml.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>saegt_udp</transport_id>
        <type>UDPv4</type>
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
          <transport_id>saegt_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- The GUID prefix `fast-discovery-server -i 0` uses. -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.0.2.10</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>20</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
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
