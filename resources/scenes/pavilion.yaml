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
    # between the vault and the supply (from 4.2 m); twelve robots at most (1.7 m apart: with
    # sixteen 1.33 m apart the plans got longer, 323 and 356 s against 304 s for twelve, at 3x the
    # compute of eight; 2026-12-24, 9282486), more wait on standby 3 m beyond the supply (to 6.44 m)
    ring: {radius: 3.4, start_angle: 0.7853981633974483, facing: centre, min_spacing: 1.7, max_radius: 3.4, outer_radius: 9.4}
