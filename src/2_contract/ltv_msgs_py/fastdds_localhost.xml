<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.x profile (Fast DDS 2.14 / rmw_fastrtps 8.4) that keeps all ROS 2
  traffic on this machine: shared memory, plus UDPv4 bound to the loopback
  interface only (any multicast is sent and joined on 127.0.0.1 only).  Used
  via FASTRTPS_DEFAULT_PROFILES_FILE together with
  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (see the Makefile), with which
  rmw_fastrtps drops multicast discovery and adds 127.0.0.1 as the only peer.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ltv_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>ltv_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="ltv_localhost_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>ltv_shm</transport_id>
          <transport_id>ltv_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!--
      Reliable writers announce what they hold every 50 ms (Fast DDS default: 3 s), so a sample
      lost on the way (a full shared-memory port under load) is asked for again within ~50 ms;
      in lockstep no later sample would reveal the gap, and the graph would wait up to 3 s
      (longer than a 1 s GNC watchdog).
    -->
    <data_writer profile_name="ltv_reliable_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
