<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 on one host with iceoryx shared memory: cyclonedds-loopback.xml plus
     SharedMemory. Needs iceoryx's RouDi daemon running (iox-roudi, Debian package iceoryx) with
     chunks large enough for a cloud: runtime/node/config/roudi.toml. Writers and readers that
     qualify (keep-last history, volatile or transient-local durability, no deadline, automatic
     liveliness, ignore-local off, at most one partition) exchange samples through iceoryx with
     local peers; everything else, and every remote peer, still goes over UDP. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Internal>
      <SocketReceiveBufferSize min="4MiB"/>
      <SocketSendBufferSize min="4MiB"/>
    </Internal>
    <SharedMemory>
      <Enable>true</Enable>
      <LogLevel>warn</LogLevel>
    </SharedMemory>
  </Domain>
</CycloneDDS>
