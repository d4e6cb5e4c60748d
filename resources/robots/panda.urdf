<?xml version="1.0"?>
<!-- SPDX-License-Identifier: BSD-3-Clause
     A 7-DoF arm of the Franka Emika Panda class with a parallel two-finger gripper, fixed base.
     Written for stamp from the public Craig-convention (modified DH) parameters:
       a     = (0, 0, 0, 0.0825, -0.0825, 0, 0.088) m
       d     = (0.333, 0, 0.316, 0, 0.384, 0, 0) m
       alpha = (0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2), flange d = 0.107 m.
     Craig's T_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta) TransZ(d) equals a URDF joint with
     origin xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), axis z.
     Limits and speeds from the data sheet. Collision geometry: cylinders, spheres, boxes.

     Gripper: the fingers are FIXED joints, modelled fully open (0.08 m gap between the finger
     pads). The opening is a grasp parameter (EndEffector::maxOpening, the part's width), not a
     planned joint; fully open is the conservative shape while approaching, and the fingers
     touching the held part are an allowed contact of the collision world. The hand is turned
     -45 deg about the flange axis, as on the real robot; the tool frame (sidecar) sits between the
     fingertips, 0.1034 m from the flange, y along the finger motion. -->
<robot name="panda">
  <link name="panda_link0">
    <collision>
      <origin xyz="-0.02 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.14"/></geometry>
    </collision>
  </link>
  <link name="panda_link1">
    <collision>
      <origin xyz="0 0 -0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.19"/></geometry>
    </collision>
  </link>
  <!-- upper arm runs along -y of link2 -->
  <link name="panda_link2">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="panda_link3">
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <!-- elbow housing and the start of the forearm (along +y of link4, at x = -0.0825) -->
  <link name="panda_link4">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.0825 0.06 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <!-- forearm: link5's frame is at the wrist, the forearm runs along its -z -->
  <link name="panda_link5">
    <collision>
      <origin xyz="0 0 -0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
    </collision>
  </link>
  <link name="panda_link6">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="panda_link7">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="panda_link8"/>
  <link name="panda_hand">
    <collision>
      <origin xyz="0 0 0.0325" rpy="0 0 0"/>
      <geometry><box size="0.06 0.2 0.065"/></geometry>
    </collision>
  </link>
  <link name="panda_leftfinger">
    <collision>
      <origin xyz="0 0.009 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.018 0.05"/></geometry>
    </collision>
  </link>
  <link name="panda_rightfinger">
    <collision>
      <origin xyz="0 -0.009 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.018 0.05"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_flange" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <joint name="panda_hand_mount" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <!-- fingers fixed fully open: pads at y = +-0.04 -->
  <joint name="panda_finger_joint1" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0.04 0.0584" rpy="0 0 0"/>
  </joint>
  <joint name="panda_finger_joint2" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 -0.04 0.0584" rpy="0 0 0"/>
  </joint>
</robot>
