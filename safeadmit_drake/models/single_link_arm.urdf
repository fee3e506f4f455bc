<?xml version="1.0"?>
<!--
  Single-link testbed of the experimental validation (Paul, Dey, Kar; a
  modified Quanser SRV02), eq.hardwareeq: J_eq w' + B_eq w = A_m V + tau_ext.
  The equivalent inertia J_eq = 0.0023 kg m^2 (motor, gears and link) is
  lumped on the joint axis, so the centre of mass does not move and only izz
  enters the dynamics; the joint damping is B_eq = 0.0844 N m s/rad. The link
  turns about z in the horizontal plane; its tip frame is at l = 0.1525 m.
  The actuator takes torque; the amplifier gain A_m is outside the model.
-->
<robot name="single_link_arm">
  <link name="base"/>
  <link name="link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.0023" iyz="0" izz="0.0023"/>
    </inertial>
    <visual>
      <origin xyz="0.07625 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder length="0.1525" radius="0.006"/></geometry>
      <material name="aluminium"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
  </link>
  <link name="end_effector"/>
  <joint name="joint" type="continuous">
    <parent link="base"/>
    <child link="link"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.0844"/>
  </joint>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link"/>
    <child link="end_effector"/>
    <origin xyz="0.1525 0 0"/>
  </joint>
  <transmission type="SimpleTransmission" name="joint_transmission">
    <actuator name="joint_motor"/>
    <joint name="joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
