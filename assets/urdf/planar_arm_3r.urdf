<?xml version="1.0"?>
<!--
  A planar three-joint arm written for grasp-harness (MIT OR Apache-2.0, like the project).
  Three revolute joints about z: shoulder, elbow and wrist, links 0.35 m, 0.30 m and a
  0.10 m finger along x in the home pose (every joint at 0), and a tip link at the end of
  the finger: the point that touches. Masses and centres of mass are the links' own
  (uniform bars); efforts are the joints' torque limits, N·m.
  Used by scenarios/door_handle_arm.toml and harness/scene/tests/manipulators.rs.
-->
<robot name="planar_arm_3r">
  <link name="base">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </visual>
  </link>

  <joint name="shoulder" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="6.0" velocity="2.0"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0123" iyz="0" izz="0.0123"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.35"/></geometry>
    </visual>
  </link>

  <joint name="elbow" type="revolute">
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="4.0" velocity="2.0"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.30"/></geometry>
    </visual>
  </link>

  <joint name="wrist" type="revolute">
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <parent link="forearm"/>
    <child link="finger"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="1.5" velocity="3.0"/>
  </joint>

  <link name="finger">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.000125" iyz="0" izz="0.000125"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.10"/></geometry>
    </visual>
  </link>

  <joint name="tip_mount" type="fixed">
    <origin xyz="0.10 0 0" rpy="0 0 0"/>
    <parent link="finger"/>
    <child link="tip"/>
  </joint>

  <link name="tip"/>
</robot>
