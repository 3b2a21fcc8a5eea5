<?xml version="1.0"?>
<!-- Loads in urdfdom but not as a model: joint j1 moves a link without inertia (ModelError, exit status 1). -->
<robot name="singular">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="ghost"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="ghost"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
