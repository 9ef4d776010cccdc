<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of every puma560-ros process on one host (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST);
  puma_runtime.isolation.isolate() points FASTRTPS_DEFAULT_PROFILES_FILE here unless it is set.

  Why: Fast DDS 2.14 (the PyPI wheels ship 2.14.5) runs a health check when a process first opens
  another process's shared-memory port (src/cpp/rtps/transport/shared_mem/SharedMemGlobal.hpp,
  Port::healthy_check). If the port's listener has been idle since the port's watchdog last looked,
  the check sleeps port_wait_timeout_ms, a third of the port creator's healthy_check_timeout_ms
  (default 1000 ms, so 333 ms), and it does so inside the participant's send lock, so every
  publisher of that process waits too (eProsima/Fast-DDS#6535): a stall of a wall-clock loop of up
  to 333 ms. With 150 ms the wait is at most 50 ms. Lower values shorten it further, but a port whose
  listener is starved for longer than healthy_check_timeout_ms during such a check is judged dead and
  replaced, which leaves its owner deaf; 150 ms stays above the longest host stall of a wall-clock
  soak on a loaded host (docs/performance.md).

  Discovery: a participant announces itself (SPDP) 5 times 100 ms apart when it starts, then every
  3 s (Fast DDS's defaults). When the node processes of a graph start together on two cores, a pair
  that misses each other's first announcements meets only at the next 3-s one: with the defaults, 3
  of 6 start-ups of the arm (puma bringup in simulated time) were ready after 3.7-4.5 s instead of
  1.4-1.8 s. 30 announcements 100 ms apart cover the whole start-up (none of 6 waited); afterwards
  the 3-s period is unchanged, so an idle graph sends no more than with the defaults.

  rmw_fastrtps (LOCALHOST) adds its own shared-memory and UDP transports after these; the first
  shared-memory transport opens the process's ports, so this one sets their timeout.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>puma_shm</transport_id>
      <type>SHM</type>
      <healthy_check_timeout_ms>150</healthy_check_timeout_ms>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="puma560_ros" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>30</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
      <userTransports>
        <transport_id>puma_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
