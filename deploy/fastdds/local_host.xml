<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.x profile for a fleet that lives on ONE host: UDPv4 restricted to the
  loopback interface (127.0.0.1).

  Nothing leaves the machine: discovery and data only bind and send on 127.0.0.1.
  Without a profile Fast DDS sends multicast discovery (239.255.0.1) out of every
  interface, so a test or a demo would announce itself on the LAN and could meet
  another host's fleet that uses the same domain id. The tests, the demo
  (deploy/run-demo.sh) and fleet_bench_dds use this file unless
  FASTRTPS_DEFAULT_PROFILES_FILE is already set.

  No shared memory: fleet programs never use it, whatever a profile says (a process
  stopped while it held the lock of its shared-memory port queue blocked the writers
  pushing into it; docs/remote-hosts.md, "Transports").

      export FASTRTPS_DEFAULT_PROFILES_FILE=deploy/fastdds/local_host.xml
-->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fleet_udpv4_loopback</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>65500</maxMessageSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fleet_local_host" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>fleet_udpv4_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
