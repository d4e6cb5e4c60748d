# stamp scene (format: resources/scenes/README.md)
format: 1
name: pavilion
description: "pavilion of 113 distinct cassettes on a barrel vault (3.6 x 4.0 m, 1.81 m high), 4 mobile manipulators (paper Sec. V-A)"
building: pavilion
supply:
  # outside the vault's corners (2.7 m from the centre)
  # in the order the parts are wanted: the feet rows first, each turn mostly picked empty before the
  # parts behind it are needed
  spiral: {base_radius: 4.2, radial_step: 0.02, gap: 0.1, order: assembly}
robots:
  - type: mobile_manipulator
    count: 4
    name: mm
    ring: {radius: 3.4, start_angle: 0.7853981633974483, facing: centre}
