<?xml version="1.0" encoding="UTF-8"?>
<!--
  The DDS participant of every wrist_singularity executable: Fast DDS's defaults, but a lease of
  one second, announced five times a second. A killed controller, plant or command node then stops
  counting as a publisher on the others' inputs within about a second (nodes/publishers.py), instead
  of Fast DDS's default 20 s. Used only when FASTRTPS_DEFAULT_PROFILES_FILE and
  FASTDDS_DEFAULT_PROFILES_FILE are both unset (nodes/entry.py).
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
</profiles>
