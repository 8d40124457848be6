<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS settings pupper_bt uses for its own processes (the ros2 bridge and the simulator) when
  FASTRTPS_DEFAULT_PROFILES_FILE is not already set. ROS QoS (reliability, history, durability)
  still comes from the code; this only changes timing:
  * writers send a heartbeat every 50 ms (default 3 s), so a reliable zero velocity or STOP is
    acknowledged in tens of milliseconds and shutdown can confirm the robot got it;
  * participants announce themselves every second (default 3 s) after a quicker initial burst,
    so a simulator started after the bridge (or the other way round) is found within about 1 s.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="pupper_bt_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="pupper_bt_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
