# stamp scene (format: resources/scenes/README.md)
format: 1
name: handover_tower
description: "tower of 15 blocks (2.4 m) by 3 KUKA arms on mobile bases and a tower crane: the top levels need handovers (paper Sec. V-D)"
building: tower
robots:
  - type: iiwa_mobile
    count: 3
    name: kuka
    ring: {radius: 1.6, start_angle: 1.5707963267948966, facing: centre}
  # The crane reaches 0.8 .. 4.0 m from its mast and tool heights 0.8 .. 3.9 m: it can place the
  # top levels but not pick from the floor, so those parts are handed over by an arm.
  - type: tower_crane
    poses:
      - {name: crane, x: 1.7320508075688772, y: 1.0, yaw: 2.0943951023931957}
