<?xml version="1.0"?>
<!-- Not well-formed XML: the link element is never closed. -->
<robot name="malformed">
  <link name="base">
</robot>
