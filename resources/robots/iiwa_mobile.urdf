<?xml version="1.0"?>
<!-- SPDX-License-Identifier: BSD-3-Clause
     A 7-DoF arm of the KUKA LBR iiwa 14 R820 class on a holonomic base (x, y, yaw), vacuum tool.
     Written for stamp from the public data sheet: segment lengths 0.36 / 0.42 / 0.40 / 0.126 m
     (base to A2, A2 to A4, A4 to A6, A6 to flange; reach 0.82 m), axis limits +-170, +-120, +-170,
     +-120, +-170, +-120, +-175 deg, speeds 85, 85, 100, 75, 130, 135, 135 deg/s. Where the A3 / A5
     axes sit along their segments is our choice (mid-segment); it does not change the kinematics.
     Collision geometry: cylinders and spheres only.

     Frames: base_origin on the floor (X_world_base); base_link at the base centre on the floor,
     x forward; arm mounted on the base top 0.15 m ahead of the centre. At zero configuration the
     arm points straight up. -->
<robot name="iiwa_mobile">
  <link name="base_origin"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>

  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.225" rpy="0 0 0"/>
      <geometry><box size="0.7 0.55 0.45"/></geometry>
    </collision>
  </link>

  <link name="iiwa_link_0">
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.14"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_1">
    <collision>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.19"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_2">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.21"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_3">
    <collision>
      <origin xyz="0 0 0.105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.21"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.085"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_4">
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_5">
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_6">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="iiwa_link_7">
    <collision>
      <origin xyz="0 0 0.023" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.046"/></geometry>
    </collision>
  </link>
  <link name="iiwa_flange"/>
  <!-- vacuum tool: stem and suction cup; tool frame (sidecar) at the cup face, z = 0.1 -->
  <link name="vacuum_tool">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
    </collision>
  </link>

  <joint name="base_x" type="prismatic">
    <parent link="base_origin"/>
    <child link="base_x_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" velocity="1.0" effort="1000"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" velocity="1.0" effort="1000"/>
  </joint>
  <joint name="base_yaw" type="revolute">
    <parent link="base_y_link"/>
    <child link="base_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" velocity="1.0" effort="1000"/>
  </joint>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="iiwa_link_0"/>
    <origin xyz="0.15 0 0.45" rpy="0 0 0"/>
  </joint>
  <!-- A1..A7: 0.15 + 0.21 = 0.36 to A2; 0.21 + 0.21 = 0.42 to A4; 0.2 + 0.2 = 0.40 to A6;
       0.08 + 0.046 = 0.126 to the flange -->
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="1.4835" effort="320"/>
  </joint>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="1.4835" effort="320"/>
  </joint>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="1.7453" effort="176"/>
  </joint>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="1.3090" effort="176"/>
  </joint>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.2689" effort="110"/>
  </joint>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="2.3562" effort="40"/>
  </joint>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543" upper="3.0543" velocity="2.3562" effort="40"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_flange"/>
    <origin xyz="0 0 0.046" rpy="0 0 0"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="iiwa_flange"/>
    <child link="vacuum_tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
