<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.x profile for the fleet: UDPv4 on every interface.

  Use on every participant of a fleet whose agents run on other hosts than the
  daemon. All traffic, same-host traffic included, goes through UDP sockets (fleet
  programs use no shared memory in any case: docs/remote-hosts.md, "Transports").
  Discovery: standard multicast SPDP on 239.255.0.1, port 7400 + 250 * domain.
  If multicast does not cross the network, use udp_only_peers.xml (initial peers)
  or the discovery-server pair ds_server.xml / ds_client.xml instead.

      export FASTRTPS_DEFAULT_PROFILES_FILE=/etc/fleet/fastdds/udp_only.xml


  See docs/remote-hosts.md.
-->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fleet_udpv4</transport_id>
        <type>UDPv4</type>
        <!-- 65500 is the UDP datagram limit Fast DDS uses by default; larger
             samples (e.g. a big World) are fragmented by RTPS. -->
        <maxMessageSize>65500</maxMessageSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fleet_udp_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>fleet_udpv4</transport_id>
        </userTransports>
        <!-- Without this Fast DDS adds its builtin transports as well. -->
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
