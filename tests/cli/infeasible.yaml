# the second slab's goal is 3 m up on a column: no mobile manipulator reaches it
format: 1
building:
  parts:
    - {name: low, box: [0.40, 0.20, 0.07], goal: {xyz: [1.0, 0, 0.035]}}
    - {name: high, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 3.035]}}
supply:
  spiral: {base_radius: 2.2}
statics:
  - name: column
    shapes: [{box: [0.3, 0.3, 3.0], xyz: [0, 0, 1.5]}]
robots:
  - type: mobile_manipulator
    ring: {radius: 1.4, start_angle: 1.5707963267948966}
