<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant profile for the twin's isolated runs and tests (ros_env.ros_environment sets
  FASTRTPS_DEFAULT_PROFILES_FILE to it unless the user has a profile file of their own).

  A participant that joins a graph after the others' initial announcements used to find them only
  at their next periodic announcement, every 3 s by default: 2.5-3 s of a run's start-up in one run
  out of two (docs/runtime.md). Announcing every 0.25 s bounds that wait; on localhost it costs a few
  small packets a second.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="maarco_isolated_run" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>250000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
