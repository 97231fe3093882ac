<?xml version="1.0" encoding="UTF-8" ?>
<!-- An example for dsr-* --dds-profile: shared memory only (no socket at all), one host.
     For several hosts, start from this file: add a UDPv4 transport whitelisted to your
     interface and a discovery server (see the Fast DDS documentation). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm</transport_id>
      <type>SHM</type>
      <segment_size>262144</segment_size>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="dsr_participant">
    <rtps>
      <userTransports>
        <transport_id>shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
