<?xml version="1.0" encoding="UTF-8"?>
<!--
  The DDS profiles of every wrist_singularity executable: Fast DDS's defaults but for two times.
  Used only when FASTRTPS_DEFAULT_PROFILES_FILE and FASTDDS_DEFAULT_PROFILES_FILE are both unset
  (nodes/entry.py).

  The participant's lease is one second, announced five times a second: a killed controller,
  plant or command node stops counting as a publisher on the others' inputs within about a second
  (nodes/publishers.py), instead of Fast DDS's default 20 s.

  A writer's heartbeat is sent every 0.1 s while a sample is not yet acknowledged, instead of
  every 3 s. A reader of another process acknowledges only after a heartbeat, so with the default
  the zero rates a stopping controller publishes were never acknowledged within its 0.5 s wait
  (nodes/publishers.py, unacknowledged); a lost sample is also repaired within 0.1 s.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="wrist_singularity_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </leaseDuration>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>200000000</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="wrist_singularity_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>100000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
