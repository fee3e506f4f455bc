<?xml version="1.0"?>
<!--
  Two-link planar arm of the simulation study (Paul, Dey, Kar; dynamics after
  Craig 1987): point masses m1 = 1.5 kg and m2 = 1.0 kg at the link tips,
  l1 = l2 = 0.3 m, joints about z, horizontal plane, frictionless.
  Zero rotational inertia makes M(q) and C(q, v) v equal the closed form.
-->
<robot name="two_link_arm">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder length="0.3" radius="0.012"/></geometry>
      <material name="steel"><color rgba="0.6 0.6 0.7 1"/></material>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.3 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder length="0.3" radius="0.01"/></geometry>
      <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <link name="end_effector"/>
  <joint name="joint1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link2"/>
    <child link="end_effector"/>
    <origin xyz="0.3 0 0"/>
  </joint>
  <transmission type="SimpleTransmission" name="joint1_transmission">
    <actuator name="joint1_motor"/>
    <joint name="joint1"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="joint2_transmission">
    <actuator name="joint2_motor"/>
    <joint name="joint2"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
