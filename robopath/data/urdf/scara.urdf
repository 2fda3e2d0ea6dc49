<?xml version="1.0"?>
<!--
  The 4-DOF SCARA robot of Yildirim (1989), Figs 2.2 and 2.4, with the parameters of Table 1 and the
  joint limits of Table 4.

  Joint 1 and joint 2 are revolute about the vertical axis (link lengths l1 = l2 = 0.5 m), joint 3 is
  prismatic along the vertical axis (d3), joint 4 rolls the gripper. Links 1 and 2 carry Table 1's
  properties (m = 3.38 kg, centre of mass at 0.25 m, Ixx = 0.0039, Iyy = 0.0011, Izz = 0.0039 kg m^2);
  joints 3-4 and the gripper are massless, so the planar 2-link model equals the thesis's. The
  payload m3 is a robopath config option (a point mass added at the tool frame).

  Limits (Table 4): position +-240 deg / +-270 deg, velocity 200 / 150 deg/s, effort 20 / 10 N m.
  URDF units are SI: 240 deg = 4.18879020 rad, 270 deg = 4.71238898 rad, 200 deg/s = 3.49065850 rad/s,
  150 deg/s = 2.61799388 rad/s. Visual geometry uses primitives only; the collision geometry (for
  obstacle clearance) is the same primitives.
-->
<robot name="scara">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.85 1"/></material>
  <material name="tool_dark"><color rgba="0.15 0.15 0.15 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.4"/></geometry>
      <material name="base_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.4"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.18879020" upper="4.18879020" velocity="3.49065850" effort="20"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="3.38"/>
      <inertia ixx="0.0039" iyy="0.0011" izz="0.0039" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.5 0.08 0.05"/></geometry>
      <material name="link_orange"/>
    </visual>
    <collision>
      <origin xyz="0.25 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.5 0.08 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898" upper="4.71238898" velocity="2.61799388" effort="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="3.38"/>
      <inertia ixx="0.0039" iyy="0.0011" izz="0.0039" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.5 0.07 0.05"/></geometry>
      <material name="link_blue"/>
    </visual>
    <collision>
      <origin xyz="0.25 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.5 0.07 0.05"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.06"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>

  <joint name="joint3" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.0" velocity="0.5" effort="100"/>
  </joint>

  <link name="link3">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.3"/></geometry>
      <material name="tool_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.3"/></geometry>
    </collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="gripper"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" velocity="6.28318531" effort="5"/>
  </joint>

  <link name="gripper">
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.02"/></geometry>
      <material name="tool_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.06 0.02 0.02"/></geometry>
    </collision>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="gripper"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
  </joint>

  <link name="tool"/>
</robot>
