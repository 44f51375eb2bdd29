<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile of the robot's nodes (h7_sim_bridge, trajectory_manager) in a multi-host
     run (README "Deployment"): fastdds_hosts.xml, and DDS bound to the robot's address on the
     hosts' subnet only (the interface whitelist). A robot with a second network (a site LAN,
     a wireless uplink) then neither announces itself there nor listens there: a participant
     on that network does not discover the robot's nodes and cannot publish /joint_commands
     or /cmd_vel to them. Set the address to the robot's own on the hosts' subnet
     (h7_bringup.hosts.ADDRESSES["robot"] here). What this does not stop: README
     "Deployment", "Who may command the robot". -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>h7_udpv4</transport_id>
      <type>UDPv4</type>
      <!-- One RTPS message per Ethernet frame (MTU 1500 less the IP and UDP headers): a
           lost frame costs one DDS fragment, re-sent alone on the reader's NACK, instead of
           the whole 64 kB datagram that IP fragmentation would drop with it. -->
      <maxMessageSize>1400</maxMessageSize>
      <interfaceWhiteList>
        <address>10.77.0.3</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="h7_robot" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>h7_udpv4</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <!-- Others keep this participant for 60 s of silence (Fast DDS: 20 s): a host cut off
           for less stays matched and its reliable topics resume where they were. A lockstep
           run whose brain is cut off crawls (every unanswered request holds the simulator
           for the manager's generation_wait_timeout, 2 s wall): a cut of 4 s simulated took
           29 s wall here. -->
      <builtin>
        <discovery_config>
          <leaseDuration>
            <sec>60</sec>
          </leaseDuration>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <!-- Every reliable writer announces what it sent every 50 ms (Fast DDS: 3 s), so that a
       reader learns of a lost fragment in time for the 250 ms generation budget. Only writers
       with unacknowledged data send these. -->
  <publisher profile_name="h7_writers" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </publisher>
</profiles>
