# stamp scene (format: resources/scenes/README.md)
format: 1
name: two_arm_stack
description: "6 boxes stacked into one tower by two fixed Panda arms with two-finger grippers (paper Sec. V-D, real-robot demo)"
building: two_arm_stack
supply: keep   # the generator's table positions, three boxes in front of each arm
robots:
  - type: panda
    poses:
      - {name: panda_right, x: 0.0, y: -0.4, yaw: 0.0}
      - {name: panda_left, x: 0.0, y: 0.4, yaw: 0.0}
