<?xml version="1.0"?>
<!-- SPDX-License-Identifier: BSD-3-Clause
     A small tower crane for stamp's scenes: vertical mast (5 m to the slewing ring), slewing jib
     (4.2 m working jib, 1.5 m counter-jib), trolley along the jib, hoist, hook rotation, vacuum
     tool under the hook. Fixed base (placed with X_world_base).

     The hook reaches high but not the floor (the paper's handover case): tool height
     = 4.4 m - hoist, hoist in [0.5, 3.6] m, so the tool stays within [0.8, 3.9] m above the ground,
     at a radius of 0.8 .. 4.0 m from the mast axis. Slewing 0.5 rad/s, trolley 1 m/s,
     hoist 0.8 m/s, hook rotation 1 rad/s. The hoist rope is not modelled as a collision body. -->
<robot name="tower_crane">
  <link name="crane_base">
    <!-- footing -->
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="1.2 1.2 0.3"/></geometry>
    </collision>
    <!-- mast, 0.3 .. 5.0 m -->
    <collision>
      <origin xyz="0 0 2.65" rpy="0 0 0"/>
      <geometry><box size="0.4 0.4 4.7"/></geometry>
    </collision>
  </link>

  <!-- slewing part, frame at the slewing ring (5.0 m) -->
  <link name="jib">
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.5 0.5 0.3"/></geometry>
    </collision>
    <!-- jib + counter-jib, 5.3 .. 5.6 m high, x from -1.5 to 4.2 m -->
    <collision>
      <origin xyz="1.35 0 0.45" rpy="0 0 0"/>
      <geometry><box size="5.7 0.3 0.3"/></geometry>
    </collision>
    <!-- counterweight -->
    <collision>
      <origin xyz="-1.2 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.6 0.6 0.6"/></geometry>
    </collision>
  </link>

  <!-- trolley, frame on the jib's underside (5.3 m) -->
  <link name="trolley">
    <collision>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="0.4 0.4 0.15"/></geometry>
    </collision>
  </link>

  <!-- hook block, frame at the rope end; hoist = rope length below the trolley (5.15 m) -->
  <link name="hook_block">
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.3 0.3 0.3"/></geometry>
    </collision>
  </link>

  <!-- rotating hook with the suction plate; tool frame (sidecar) at the plate face, z = -0.45,
       tool z axis pointing down -->
  <link name="hook">
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.43" rpy="0 0 0"/>
      <geometry><box size="0.16 0.16 0.04"/></geometry>
    </collision>
  </link>

  <joint name="slew" type="revolute">
    <parent link="crane_base"/>
    <child link="jib"/>
    <origin xyz="0 0 5.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" velocity="0.5" effort="1000"/>
  </joint>
  <joint name="trolley" type="prismatic">
    <parent link="jib"/>
    <child link="trolley"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.8" upper="4.0" velocity="1.0" effort="1000"/>
  </joint>
  <joint name="hoist" type="prismatic">
    <parent link="trolley"/>
    <child link="hook_block"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.5" upper="3.6" velocity="0.8" effort="1000"/>
  </joint>
  <joint name="hook_rotation" type="revolute">
    <parent link="hook_block"/>
    <child link="hook"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" velocity="1.0" effort="100"/>
  </joint>
</robot>
