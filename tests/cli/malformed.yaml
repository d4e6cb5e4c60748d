format: 1
building: wall
robots:
  - type: mobile_manipulator
    ring: {radius: 2.2
    count: 2
