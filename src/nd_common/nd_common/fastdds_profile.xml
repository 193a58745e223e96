<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS defaults for the project's processes (FASTRTPS_DEFAULT_PROFILES_FILE).

  A reliable writer repairs a sample the transport dropped (e.g. a full shared-memory port queue
  while the reader's process is busy) only when a heartbeat makes the reader ask for it again.
  Fast DDS's default heartbeat period is 3 s, so a dropped sample on a low-rate topic (markers,
  every 20th tick) can hold back that topic for seconds, and is lost for good if its writer exits
  first. A 50 ms period makes the repair quick; heartbeats are only sent while samples are unacknowledged.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="nd_default_data_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
