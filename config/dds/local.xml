<?xml version="1.0" encoding="UTF-8"?>
<!--
  Gust DDS profile for every component on ONE host (the default).
  Shared memory first, with a 16 MiB segment so a 1 MB map or cloud fits many times;
  UDPv4 stays enabled for discovery and for tools on other hosts.
  Reliability timings: Fast DDS defaults delay NACK and heartbeat responses, so a
  fragmented 1 MB sample stalls ~22 ms per round trip; zero delays remove that.
  Use: export FASTRTPS_DEFAULT_PROFILES_FILE=config/dds/local.xml, or --dds-profile.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>gust_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <maxMessageSize>4194304</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>gust_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="gust_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>gust_shm</transport_id>
          <transport_id>gust_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <data_writer profile_name="gust_writer">
      <times>
        <initialHeartbeatDelay><nanosec>0</nanosec></initialHeartbeatDelay>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
        <nackSupressionDuration><sec>0</sec><nanosec>0</nanosec></nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="gust_reader">
      <times>
        <initialAcknackDelay><sec>0</sec><nanosec>0</nanosec></initialAcknackDelay>
        <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
