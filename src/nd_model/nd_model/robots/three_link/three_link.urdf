<?xml version="1.0"?>
<!-- Planar three-link arm of the project (thesis appendix A; lengths in docs/ARCHITECTURE.md, Scenarios).
     Generated table: links are uniform rods, 3 kg/m, radius 0.04 m. The world->base_link joint
     turns base_link so that its x-y plane is vertical (base y = world up): the arm moves
     in the vertical plane under gravity; q = 0 is the arm stretched along +x. -->
<robot name="three_link">
  <link name="world"><inertial><origin xyz="0 0 0"/><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><cylinder radius="0.08" length="0.1"/></geometry></visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="400.0" velocity="30.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="3"/><inertia ixx="0.0024" ixy="0" ixz="0" iyy="0.2512" iyz="0" izz="0.2512"/></inertial>
    <visual><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="1.0"/></geometry></visual>
    <collision><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="1.0"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="250.0" velocity="30.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.4 0 0" rpy="0 0 0"/><mass value="2.4"/><inertia ixx="0.00192" ixy="0" ixz="0" iyy="0.12896" iyz="0" izz="0.12896"/></inertial>
    <visual><origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.8"/></geometry></visual>
    <collision><origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.8"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="120.0" velocity="30.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0.3 0 0" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.00144" ixy="0" ixz="0" iyy="0.05472" iyz="0" izz="0.05472"/></inertial>
    <visual><origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.6"/></geometry></visual>
    <collision><origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.6"/></geometry></collision>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="link3"/>
    <child link="ee_link"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>
  <!-- PyBullet gives links without <inertial> 1 kg: frame links carry an explicit zero one. -->
  <link name="ee_link"><inertial><origin xyz="0 0 0"/><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>
