# Three slabs, one robot: plans in a few seconds (the CLI tests' scene).
format: 1
name: tiny_tower
description: "3 slabs, 1 mobile manipulator"
building:
  parts:
    - {name: s0, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.035]}}
    - {name: s1, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.105], rpy: [0, 0, 1.5707963267948966]}}
    - {name: s2, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.175]}}
supply:
  spiral: {base_radius: 2.2}
robots:
  - type: mobile_manipulator
    ring: {radius: 1.4}
