<?xml version="1.0" encoding="UTF-8" ?>
<!--
  roachlab QoS: the one file every service loads (deploy/qos/roachlab_qos.xml, or the file named by
  - -qos-file / ROACHLAB_QOS_FILE). Code asks for a profile by topic role; the role of each topic
  is in common/dds/include/roachlab/dds/topics.hpp and docs/topics.md explains every choice.

  Naming: participant.<transport> for participants; <role>.writer and <role>.reader for endpoints.
  Durations are <sec>/<nanosec>.

  Every endpoint keeps up to 256 instances (keys: robot, rigid body, camera, service) of up to 20
  samples each (every history depth here is at most 4). Fast DDS's default is 10 instances: a Motive stream with 11 rigid bodies, or an 11th service on the domain, would
  be dropped by every reader (the interop test writes 12 keys per topic to hold this).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>roachlab_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <transport_descriptor>
        <!-- UDP on 127.0.0.1 only: a single-host lab (or the simulator) that must not put any
             packet on a real network. Discovery is unicast to the local ports of the first 32
             participants (no multicast). -->
        <transport_id>roachlab_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <!-- Camera images (up to ~1 MB) must fit one shared-memory buffer: 4 MiB segment. -->
        <transport_id>roachlab_shm</transport_id>
        <type>SHM</type>
        <segment_size>4194304</segment_size>
      </transport_descriptor>
    </transport_descriptors>

    <!-- ===================================================================== participants -->
    <!-- Default: shared memory between processes of one host, UDP between hosts. -->
    <participant profile_name="participant.default" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- A participant that vanishes is forgotten after 3 s (Fast DDS default: 20 s). -->
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>roachlab_shm</transport_id>
          <transport_id>roachlab_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- UDP only: required across network namespaces and wherever /dev/shm is not shared. -->
    <participant profile_name="participant.udp">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>roachlab_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Loopback UDP only: every participant on this host, nothing on the network. Used by the
         tests and the single-host simulator demo. -->
    <participant profile_name="participant.loopback">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <userTransports>
          <transport_id>roachlab_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Shared memory only: all services on one host, no network traffic at all. -->
    <participant profile_name="participant.shm">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>roachlab_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- ============================================================ control_command -->
    <!-- MotorCommand, planner -> radio_gateway, 10 Hz. Reliable, newest only; a sample older
         than 200 ms is dropped (lifespan); 120 ms deadline = 100 ms period + 20 ms jitter;
         liveliness is asserted by every write, lost after 300 ms of silence. One owner:
         EXCLUSIVE ownership, so the gateway gets the commands of the strongest live writer only
         (the planner's 100 by default; a hot standby runs with a lower strength and takes over
         when the primary's liveliness is lost). -->
    <data_writer profile_name="control_command.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>10000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>120000000</nanosec></period></deadline>
        <lifespan><duration><sec>0</sec><nanosec>200000000</nanosec></duration></lifespan>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>300000000</nanosec></lease_duration>
        </liveliness>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>100</value></ownershipStrength>
      </qos>
    </data_writer>
    <data_reader profile_name="control_command.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>120000000</nanosec></period></deadline>
        <lifespan><duration><sec>0</sec><nanosec>200000000</nanosec></duration></lifespan>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>300000000</nanosec></lease_duration>
        </liveliness>
        <ownership><kind>EXCLUSIVE</kind></ownership>
      </qos>
    </data_reader>

    <!-- ================================================================ sensor_pose -->
    <!-- RigidBodyPose, mocap -> planner/recorder, 100-240 Hz. Best effort, newest only: a lost
         frame is replaced by the next one within ~8 ms. Deadline 50 ms: ~6 frames missing. -->
    <data_writer profile_name="sensor_pose.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="sensor_pose.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- =========================================================== sensor_telemetry -->
    <!-- RobotTelemetry, radio_gateway -> planner/recorder, 10 Hz (one per exchange). Best
         effort, newest only. Deadline 200 ms: two exchanges without a reply. -->
    <data_writer profile_name="sensor_telemetry.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>200000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="sensor_telemetry.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>200000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- =============================================================== camera_image -->
    <!-- CameraImage, camera -> vision_features, 10 Hz, up to 2 MiB. Best effort, newest only;
         memory grows with the actual image size instead of preallocating the 2 MiB bound. -->
    <data_writer profile_name="camera_image.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>200000000</nanosec></period></deadline>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="camera_image.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>200000000</nanosec></period></deadline>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- =========================================================== terrain_features -->
    <!-- TerrainFeatures, vision_features -> planner/recorder, 10 Hz, ~100 bytes. Reliable (a
         feature vector is small and the planner conditions every rollout on it), newest only.
         Deadline 300 ms: the planner reports stale features beyond that. -->
    <data_writer profile_name="terrain_features.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>300000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="terrain_features.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>300000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- ============================================================= latched_config -->
    <!-- PathSpec and other configuration: reliable, the last value kept for late joiners. -->
    <data_writer profile_name="latched_config.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="latched_config.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- ============================================================= planner_status -->
    <!-- PlannerStatus, planner -> monitor/recorder, 10 Hz. Best effort, newest only. -->
    <data_writer profile_name="planner_status.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>250000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="planner_status.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>250000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- ============================================================= service_status -->
    <!-- ServiceStatus, every service -> monitor, 1 Hz and on change. Reliable and latched so a
         monitor started later sees every service's last state at once. -->
    <data_writer profile_name="service_status.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <deadline><period><sec>2</sec><nanosec>500000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="service_status.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <deadline><period><sec>2</sec><nanosec>500000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- ================================================================ sim_control -->
    <!-- SimControl, tools -> sim: reset requests. Reliable so none is lost; volatile so a
         restarted simulator does not replay an old reset. -->
    <data_writer profile_name="sim_control.writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="sim_control.reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>5120</max_samples><max_instances>256</max_instances><max_samples_per_instance>20</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
