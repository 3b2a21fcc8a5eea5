<?xml version="1.0"?>
<!-- A small branched robot for the `unidyn info` tests: every URDF joint type, a fixed joint merging a link with an
     inertia (tool) and one without (marker, placed with pitch = pi/2), a continuous joint without <limit>, an axis
     that is not unit length and a mimic joint (both warnings).
     Total mass 19.25. Children of a link load in joint-name order: a1, a2, b1, b2, c, d. -->
<robot name="branched">
  <link name="base">
    <inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="10"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial>
  </link>
  <link name="a1">
    <inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="a2">
    <inertial><origin xyz="0 0 0.15" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="0.25"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="marker"/>
  <link name="b1">
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="3"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="b2">
    <inertial><origin xyz="0 0.1 0" rpy="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="c">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="d">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>

  <joint name="j_a1" type="revolute">
    <parent link="base"/><child link="a1"/><origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="j_a2" type="continuous">
    <parent link="a1"/><child link="a2"/><origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 2 0"/>
  </joint>
  <joint name="j_tool" type="fixed">
    <parent link="a2"/><child link="tool"/><origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/>
  </joint>
  <joint name="j_b1" type="prismatic">
    <parent link="base"/><child link="b1"/><origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="100" velocity="1"/>
  </joint>
  <joint name="j_b2" type="revolute">
    <parent link="b1"/><child link="b2"/><origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="5" velocity="4"/>
    <mimic joint="j_b1" multiplier="-2" offset="0.5"/>
  </joint>
  <joint name="j_c" type="floating">
    <parent link="base"/><child link="c"/><origin xyz="0 0.5 0" rpy="0 0 0"/>
  </joint>
  <joint name="j_d" type="planar">
    <parent link="c"/><child link="d"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j_marker" type="fixed">
    <parent link="base"/><child link="marker"/><origin xyz="1 2 3" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
