# stamp scene (format: resources/scenes/README.md)
format: 1
name: wall
description: "wall of 36 bricks in running bond (3.25 m), 4 mobile manipulators on a ring, supply spiral (paper Sec. V-A)"
building: wall
supply:
  spiral: {base_radius: 3.0, radial_step: 0.05, gap: 0.1}
robots:
  - type: mobile_manipulator
    count: 4
    name: mm
    # between the wall (1.63 m from the centre at its ends) and the supply (from 2.75 m); ten
    # robots at most (1.25 m apart), more wait on standby 4.25 m beyond the supply (to 4.75 m),
    # clear of the approaches to it
    ring: {radius: 2.2, start_angle: 0.7853981633974483, facing: centre, min_spacing: 1.25, max_radius: 2.2, outer_radius: 9.0}
