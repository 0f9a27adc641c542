<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.x profile for a fleet that lives on ONE host: shared memory plus
  UDPv4 restricted to the loopback interface (127.0.0.1).

  Nothing leaves the machine: data between processes goes through shared-memory
  segments in /dev/shm, and the UDP transport (discovery, and the fallback path)
  only binds and sends on 127.0.0.1. Without a profile Fast DDS sends multicast
  discovery (239.255.0.1) out of every interface, so a test or a demo would
  announce itself on the LAN and could meet another host's fleet that uses the
  same domain id. The tests, the demo (deploy/run-demo.sh) and fleet_bench_dds
  use this file unless FASTRTPS_DEFAULT_PROFILES_FILE is already set.

  Differences from its neighbours: shm_udp.xml is the same transports on every
  interface (agents on other hosts can join); loopback_only.xml is UDP on
  127.0.0.1 without shared memory (to exercise the socket path).

      export FASTRTPS_DEFAULT_PROFILES_FILE=deploy/fastdds/local_host.xml

  Requirements of the shared-memory transport (same /dev/shm, same user; stale
  segments after crashes: fastdds shm clean) are in docs/remote-hosts.md.
-->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fleet_shm</transport_id>
        <type>SHM</type>
        <!-- Fast DDS defaults, written out: 512 KiB segment per participant,
             512 messages per port queue, 1 s health check of peer ports. -->
        <segment_size>524288</segment_size>
        <port_queue_capacity>512</port_queue_capacity>
        <healthy_check_timeout_ms>1000</healthy_check_timeout_ms>
      </transport_descriptor>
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
        <!-- SHM first: Fast DDS prefers it for peers on the same host. -->
        <userTransports>
          <transport_id>fleet_shm</transport_id>
          <transport_id>fleet_udpv4_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
