<?xml version="1.0"?>
<!-- SPDX-License-Identifier: BSD-3-Clause
     stamp's default robot, sized after the paper's (Hartmann et al., Section V): a box base on
     planar x / y / yaw joints, capsule links (cylinder + end spheres), two hinge joints and a wrist
     rotation, vacuum tool. Written for stamp; collision geometry only, SI units.

     Frames: base_origin is where the robot instance is placed (X_world_base), on the floor.
     base_link: floor level at the base centre, x forward; base 0.5 x 0.5 x 0.3 m, shoulder pitch
     axis on a column at 0.7 m height. At zero configuration the arm points straight up; positive
     shoulder / elbow angles tilt it forward (+x). Upper arm 0.9 m, forearm 0.22 m, wrist + suction
     cup 0.08 m. With the tool pointing down (shoulder + elbow = pi) the tool height is
     0.4 m + 0.9 m * sin(elevation of the upper arm): it picks a 0.15 m high brick off the floor
     0.86 m in front of the base centre and places at up to 1.2 m tool height 0.41 m in front of
     it (elbow 2.67 rad, wrist still clear of the upper arm). -->
<robot name="mobile_manipulator">
  <link name="base_origin"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>

  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.5 0.5 0.3"/></geometry>
    </collision>
    <!-- shoulder column on top of the base -->
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.4"/></geometry>
    </collision>
  </link>

  <link name="upper_arm">
    <collision>
      <origin xyz="0 0 0.45" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.9"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.9" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <link name="forearm">
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.22"/></geometry>
    </collision>
  </link>

  <!-- wrist rotation housing and suction cup; the tool frame (sidecar) is at the cup face, z = 0.08 -->
  <link name="wrist_link">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.02"/></geometry>
    </collision>
  </link>

  <!-- holonomic base: prismatic x, prismatic y, revolute yaw (the paper's planar joints) -->
  <joint name="base_x" type="prismatic">
    <parent link="base_origin"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" velocity="1.0" effort="1000"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" velocity="1.0" effort="1000"/>
  </joint>
  <joint name="base_yaw" type="revolute">
    <parent link="base_y_link"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" velocity="1.5" effort="1000"/>
  </joint>

  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.7" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.1" upper="2.1" velocity="1.5" effort="200"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.9" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" velocity="1.5" effort="100"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.22" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="1.5" effort="50"/>
  </joint>
</robot>
