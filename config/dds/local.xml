<?xml version="1.0" encoding="UTF-8"?>
<!--
  Gust DDS profile for every component on ONE host (the default).
  UDPv4 on the loopback only, with 4 MiB socket buffers so a 1 MB map or cloud fits.
  No shared memory: with Fast DDS 2.9's SHM transport a process that is SIGKILLed and
  restarted (gust_launch's restart) is rediscovered seconds late, may get nothing at all
  from peers that were running before it (a restarted gust_force_estimator received no
  imu / rotor_speeds / pose for 100 s), and writers to the dead process delivered 2 s
  late (the sim dropped the NMPC's setpoints as stale): tests/launch/chaos_flight_test.cpp.
  Reliability timings: Fast DDS defaults delay NACK and heartbeat responses, so a
  fragmented 1 MB sample stalls ~22 ms per round trip; zero delays remove that.
  Use: export FASTRTPS_DEFAULT_PROFILES_FILE=config/dds/local.xml, or --dds-profile.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>gust_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="gust_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>gust_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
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
