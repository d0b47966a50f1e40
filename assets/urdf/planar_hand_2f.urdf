<?xml version="1.0"?>
<!--
  A small planar two-finger hand written for grasp-harness (MIT OR Apache-2.0, like the project).
  The palm is the base link; two fingers hang from it along -y in the home pose (every joint
  at 0), 0.08 m apart: each a proximal joint at the palm and a distal joint 0.07 m below it,
  about z (the hand's plane is x-y), a 0.05 m distal link and a tip link at its end (the point
  that touches). The fingers are mirror images: the left one at x = -0.04 m, the right one at
  x = +0.04 m. Masses and centres of mass are the links' own (uniform bars); efforts are the
  joints' torque limits, N·m.
  Used by scenarios/pinch_hand.toml and harness/scene/tests/manipulators.rs (each finger is the
  chain from base_link = "palm" to tip_link = "left_tip" or "right_tip").
-->
<robot name="planar_hand_2f">
  <link name="palm">
    <inertial>
      <origin xyz="0 0.02 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <origin xyz="0 0.02 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.04 0.03"/></geometry>
    </visual>
  </link>

  <!-- the left finger -->
  <joint name="left_proximal" type="revolute">
    <origin xyz="-0.04 0 0" rpy="0 0 0"/>
    <parent link="palm"/>
    <child link="left_proximal_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="1.5" effort="0.6" velocity="3.0"/>
  </joint>

  <link name="left_proximal_link">
    <inertial>
      <origin xyz="0 -0.035 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.000001" iyz="0" izz="0.00002"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.035 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.008" length="0.07"/></geometry>
    </visual>
  </link>

  <joint name="left_distal" type="revolute">
    <origin xyz="0 -0.07 0" rpy="0 0 0"/>
    <parent link="left_proximal_link"/>
    <child link="left_distal_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="0.3" effort="0.4" velocity="3.0"/>
  </joint>

  <link name="left_distal_link">
    <inertial>
      <origin xyz="0 -0.025 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="0.000007" ixy="0" ixz="0" iyy="0.0000005" iyz="0" izz="0.000007"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.025 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.007" length="0.05"/></geometry>
    </visual>
  </link>

  <joint name="left_tip_mount" type="fixed">
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <parent link="left_distal_link"/>
    <child link="left_tip"/>
  </joint>

  <link name="left_tip"/>

  <!-- the right finger: the left one mirrored in x = 0 (its joints turn the other way) -->
  <joint name="right_proximal" type="revolute">
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <parent link="palm"/>
    <child link="right_proximal_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="0.5" effort="0.6" velocity="3.0"/>
  </joint>

  <link name="right_proximal_link">
    <inertial>
      <origin xyz="0 -0.035 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.000001" iyz="0" izz="0.00002"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.035 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.008" length="0.07"/></geometry>
    </visual>
  </link>

  <joint name="right_distal" type="revolute">
    <origin xyz="0 -0.07 0" rpy="0 0 0"/>
    <parent link="right_proximal_link"/>
    <child link="right_distal_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="1.8" effort="0.4" velocity="3.0"/>
  </joint>

  <link name="right_distal_link">
    <inertial>
      <origin xyz="0 -0.025 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="0.000007" ixy="0" ixz="0" iyy="0.0000005" iyz="0" izz="0.000007"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.025 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.007" length="0.05"/></geometry>
    </visual>
  </link>

  <joint name="right_tip_mount" type="fixed">
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <parent link="right_distal_link"/>
    <child link="right_tip"/>
  </joint>

  <link name="right_tip"/>
</robot>
