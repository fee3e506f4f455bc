<?xml version="1.0"?>
<!--
  A small spatial arm for the generic URDF path: a base yaw joint (about z),
  then a shoulder and an elbow pitching about their y axes, links of 0.3 m
  with 1.0 kg and 0.6 kg near their tips, and a tip frame "tool". Three
  joints for a three-axis task space (x, y, z); gravity acts when the
  scenario turns it on.
-->
<robot name="spatial_3dof_arm">
  <link name="base"/>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry><cylinder length="0.1" radius="0.03"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
    </visual>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder length="0.3" radius="0.015"/></geometry>
      <material name="steel"><color rgba="0.6 0.6 0.7 1"/></material>
    </visual>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder length="0.3" radius="0.012"/></geometry>
      <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <link name="tool"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="turret"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="40" velocity="3"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0" upper="2.0" effort="40" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="20" velocity="3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0"/>
  </joint>
  <transmission type="SimpleTransmission" name="yaw_transmission">
    <actuator name="yaw_motor"/><joint name="yaw"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="shoulder_transmission">
    <actuator name="shoulder_motor"/><joint name="shoulder"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="elbow_transmission">
    <actuator name="elbow_motor"/><joint name="elbow"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
