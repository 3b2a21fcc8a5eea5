<?xml version="1.0"?>
<!-- written by unidyn::urdf::toUrdf (include/unidyn/io/urdf_writer.hpp) -->
<robot name="space_robot_2arms">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="500"/>
      <inertia ixx="83.333333333333329" ixy="0" ixz="0" iyy="83.333333333333329" iyz="0" izz="83.333333333333329"/>
    </inertial>
  </link>
  <joint name="arm1_joint1" type="revolute">
    <parent link="base"/>
    <child link="arm1_link1"/>
    <origin xyz="0 0.5 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="150" velocity="2"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.01 -0.0050000000000000001 0.14999999999999999" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.10000000000000003" ixy="0.002" ixz="-0.0029999999999999992" iyy="0.095000000000000029" iyz="0.00099999999999999915" izz="0.021999999999999999"/>
    </inertial>
  </link>
  <joint name="arm1_joint2" type="revolute">
    <parent link="arm1_link1"/>
    <child link="arm1_link2"/>
    <origin xyz="0 0 0.29999999999999999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="150" velocity="2"/>
  </joint>
  <link name="arm1_link2">
    <inertial>
      <origin xyz="-0.0080000000000000002 0.0060000000000000001 0.25" rpy="0 0 0"/>
      <mass value="11"/>
      <inertia ixx="0.23999999999999999" ixy="-0.002" ixz="0.0040000000000000001" iyy="0.2350000000000001" iyz="-0.0029999999999999992" izz="0.02"/>
    </inertial>
  </link>
  <joint name="arm1_joint3" type="revolute">
    <parent link="arm1_link2"/>
    <child link="arm1_link3"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <link name="arm1_link3">
    <inertial>
      <origin xyz="0.0060000000000000001 0.0080000000000000002 0.22500000000000001" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.17799999999999994" ixy="0.0015" ixz="-0.0019999999999999983" iyy="0.17199999999999993" iyz="0.0029999999999999957" izz="0.017999999999999999"/>
    </inertial>
  </link>
  <joint name="arm1_joint4" type="revolute">
    <parent link="arm1_link3"/>
    <child link="arm1_link4"/>
    <origin xyz="0 0 0.45000000000000001" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="arm1_link4">
    <inertial>
      <origin xyz="-0.0050000000000000001 -0.0070000000000000001 0.20000000000000001" rpy="0 0 0"/>
      <mass value="9"/>
      <inertia ixx="0.12800000000000006" ixy="-0.001" ixz="0.0019999999999999992" iyy="0.124" iyz="0.0014999999999999996" izz="0.016"/>
    </inertial>
  </link>
  <joint name="arm1_joint5" type="revolute">
    <parent link="arm1_link4"/>
    <child link="arm1_link5"/>
    <origin xyz="0 0 0.40000000000000002" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="60" velocity="2.5"/>
  </joint>
  <link name="arm1_link5">
    <inertial>
      <origin xyz="0.0070000000000000001 0.0040000000000000001 0.17499999999999999" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.089000000000000024" ixy="0.001" ixz="-0.0014999999999999996" iyy="0.085999999999999993" iyz="-0.001" izz="0.014"/>
    </inertial>
  </link>
  <joint name="arm1_joint6" type="revolute">
    <parent link="arm1_link5"/>
    <child link="arm1_link6"/>
    <origin xyz="0 0 0.34999999999999998" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="40" velocity="2.5"/>
  </joint>
  <link name="arm1_link6">
    <inertial>
      <origin xyz="-0.0040000000000000001 0.006000000000000001 0.14999999999999999" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.050000000000000017" ixy="-0.00080000000000000004" ixz="0.0010000000000000005" iyy="0.048000000000000015" iyz="0.0011999999999999992" izz="0.010999999999999999"/>
    </inertial>
  </link>
  <joint name="arm1_joint7" type="revolute">
    <parent link="arm1_link6"/>
    <child link="arm1_link7"/>
    <origin xyz="0 0 0.29999999999999999" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="40" velocity="2.5"/>
  </joint>
  <link name="arm1_link7">
    <inertial>
      <origin xyz="0.0030000000000000001 -0.002 0.050000000000000003" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.007000000000000001" ixy="0.00020000000000000004" ixz="-0.00029999999999999992" iyy="0.0067999999999999988" iyz="9.9999999999999991e-05" izz="0.0071999999999999998"/>
    </inertial>
  </link>
  <joint name="arm1_ee_joint" type="fixed">
    <parent link="arm1_link7"/>
    <child link="arm1_ee"/>
    <origin xyz="0 0 0.10000000000000001" rpy="0 0 0"/>
  </joint>
  <link name="arm1_ee"/>
  <joint name="arm2_joint1" type="revolute">
    <parent link="base"/>
    <child link="arm2_link1"/>
    <origin xyz="0 -0.5 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="150" velocity="2"/>
  </joint>
  <link name="arm2_link1">
    <inertial>
      <origin xyz="0.01 -0.0050000000000000001 0.14999999999999999" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.10000000000000003" ixy="0.002" ixz="-0.0029999999999999992" iyy="0.095000000000000029" iyz="0.00099999999999999915" izz="0.021999999999999999"/>
    </inertial>
  </link>
  <joint name="arm2_joint2" type="revolute">
    <parent link="arm2_link1"/>
    <child link="arm2_link2"/>
    <origin xyz="0 0 0.29999999999999999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="150" velocity="2"/>
  </joint>
  <link name="arm2_link2">
    <inertial>
      <origin xyz="-0.0080000000000000002 0.0060000000000000001 0.25" rpy="0 0 0"/>
      <mass value="11"/>
      <inertia ixx="0.23999999999999999" ixy="-0.002" ixz="0.0040000000000000001" iyy="0.2350000000000001" iyz="-0.0029999999999999992" izz="0.02"/>
    </inertial>
  </link>
  <joint name="arm2_joint3" type="revolute">
    <parent link="arm2_link2"/>
    <child link="arm2_link3"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <link name="arm2_link3">
    <inertial>
      <origin xyz="0.0060000000000000001 0.0080000000000000002 0.22500000000000001" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.17799999999999994" ixy="0.0015" ixz="-0.0019999999999999983" iyy="0.17199999999999993" iyz="0.0029999999999999957" izz="0.017999999999999999"/>
    </inertial>
  </link>
  <joint name="arm2_joint4" type="revolute">
    <parent link="arm2_link3"/>
    <child link="arm2_link4"/>
    <origin xyz="0 0 0.45000000000000001" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="2"/>
  </joint>
  <link name="arm2_link4">
    <inertial>
      <origin xyz="-0.0050000000000000001 -0.0070000000000000001 0.20000000000000001" rpy="0 0 0"/>
      <mass value="9"/>
      <inertia ixx="0.12800000000000006" ixy="-0.001" ixz="0.0019999999999999992" iyy="0.124" iyz="0.0014999999999999996" izz="0.016"/>
    </inertial>
  </link>
  <joint name="arm2_joint5" type="revolute">
    <parent link="arm2_link4"/>
    <child link="arm2_link5"/>
    <origin xyz="0 0 0.40000000000000002" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="60" velocity="2.5"/>
  </joint>
  <link name="arm2_link5">
    <inertial>
      <origin xyz="0.0070000000000000001 0.0040000000000000001 0.17499999999999999" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.089000000000000024" ixy="0.001" ixz="-0.0014999999999999996" iyy="0.085999999999999993" iyz="-0.001" izz="0.014"/>
    </inertial>
  </link>
  <joint name="arm2_joint6" type="revolute">
    <parent link="arm2_link5"/>
    <child link="arm2_link6"/>
    <origin xyz="0 0 0.34999999999999998" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="40" velocity="2.5"/>
  </joint>
  <link name="arm2_link6">
    <inertial>
      <origin xyz="-0.0040000000000000001 0.006000000000000001 0.14999999999999999" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.050000000000000017" ixy="-0.00080000000000000004" ixz="0.0010000000000000005" iyy="0.048000000000000015" iyz="0.0011999999999999992" izz="0.010999999999999999"/>
    </inertial>
  </link>
  <joint name="arm2_joint7" type="revolute">
    <parent link="arm2_link6"/>
    <child link="arm2_link7"/>
    <origin xyz="0 0 0.29999999999999999" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="40" velocity="2.5"/>
  </joint>
  <link name="arm2_link7">
    <inertial>
      <origin xyz="0.0030000000000000001 -0.002 0.050000000000000003" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.007000000000000001" ixy="0.00020000000000000004" ixz="-0.00029999999999999992" iyy="0.0067999999999999988" iyz="9.9999999999999991e-05" izz="0.0071999999999999998"/>
    </inertial>
  </link>
  <joint name="arm2_ee_joint" type="fixed">
    <parent link="arm2_link7"/>
    <child link="arm2_ee"/>
    <origin xyz="0 0 0.10000000000000001" rpy="0 0 0"/>
  </joint>
  <link name="arm2_ee"/>
</robot>
