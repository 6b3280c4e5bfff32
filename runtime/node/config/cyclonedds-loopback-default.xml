<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10's defaults, on lo only: the baseline the tuned file is measured against
     (runtime/node/README.md). Only the interface is chosen, so the comparison is on the same
     path; message size, fragment size and socket buffers are Cyclone's defaults. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
    </General>
  </Domain>
</CycloneDDS>
