<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 on one host, tuned for LiDAR clouds of several MB (use it with
     CYCLONEDDS_URI=file://$PWD/runtime/node/config/cyclonedds-loopback.xml).
     Why each setting (measurements: runtime/node/README.md):
     - lo only: the node, the driver and the consumers share this host. lo cannot multicast,
       Cyclone then discovers over unicast to the local ports (it says so once at start-up).
     - 64 kB UDP messages and fragments: a 2 MB cloud is 33 datagrams instead of ~1,600 of
       1,344 B, so the kernel and Cyclone touch each byte far less often.
     - 4 MiB socket buffers: a whole cloud fits in the receive buffer; with the default the burst
       overflows it, lost fragments wait for Cyclone's 100 ms retransmit cycle (best effort: the
       sample is lost). The kernel caps the size at net.core.rmem_max / wmem_max: Cyclone
       refuses to start when it cannot get the minimum, so raise those first if it says so
       (sysctl -w net.core.rmem_max=4194304 net.core.wmem_max=4194304). -->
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
  </Domain>
</CycloneDDS>
