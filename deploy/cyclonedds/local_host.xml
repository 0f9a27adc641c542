<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS 0.10 configuration for a fleet that lives on ONE host, the counterpart
  of deploy/fastdds/local_host.xml: UDP on the loopback interface only, no multicast
  at all, discovery by unicast to 127.0.0.1 alone.

  Nothing leaves the machine: the only interface is lo, multicast is off (so SPDP
  goes to the peer list only), and the only peer is 127.0.0.1 (Cyclone sends its
  participant announcements to the well-known unicast discovery ports of participant
  indices 0..MaxAutoParticipantIndex there, which is how it finds the Fast DDS
  participants of the same domain on this host, and they answer it).

      export CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/local_host.xml

  fleet_cyclone_agent and the Cyclone tests use this file unless CYCLONEDDS_URI is
  already set. Timing matches the Fast DDS participants of service/dds: a 2 s
  participant lease announced every 0.5 s, and a 50 ms heartbeat on reliable writers
  (the fleet's stream writers'; docs/interop.md).
-->
<CycloneDDS>
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>2 s</LeaseDuration>
      <SPDPInterval>0.5 s</SPDPInterval>
    </Discovery>
    <Internal>
      <HeartbeatInterval>50 ms</HeartbeatInterval>
    </Internal>
  </Domain>
</CycloneDDS>
