<?xml version="1.0" encoding="UTF-8"?>
<!--
  Gust DDS profile of the Fast DDS DISCOVERY SERVER, for networks without multicast
  (docs/deployment.md, "Without multicast"). One server on a host every other host can
  reach (the vehicle):
      fast-discovery-server -x config/dds/discovery-server.xml       (Debian fastdds-tools)
  and every Gust process, with config/dds/network.xml, pointed at it:
      export ROS_DISCOVERY_SERVER=<server address>:11811   (compose: GUST_DISCOVERY_SERVER)
  The server is server 0 of ROS_DISCOVERY_SERVER (its GUID prefix below is the one that
  variable implies for position 0) and listens on UDP port 11811 of every interface, so
  the file needs no editing per host. UDPv4 only, like network.xml; no multicast locator:
  discovery is unicast to and from the server, and the data flows directly between the
  processes. tests/deploy/discovery_server_flight_test.cpp flies with it.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>gust_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="gust_discovery_server" is_default_profile="true">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <userTransports>
          <transport_id>gust_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>0.0.0.0</address>
                <port>11811</port>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
