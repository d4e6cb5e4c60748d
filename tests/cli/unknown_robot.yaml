# a robot type that does not exist
format: 1
building: wall
supply:
  spiral: {base_radius: 3.0}
robots:
  - type: ur5
    ring: {radius: 2.2}
