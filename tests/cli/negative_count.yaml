# a negative number of robots
format: 1
building: wall
supply:
  spiral: {base_radius: 3.0}
robots:
  - type: mobile_manipulator
    count: -3
    ring: {radius: 2.2}
