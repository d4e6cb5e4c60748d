# stamp scene (format: resources/scenes/README.md)
format: 1
name: well
description: "well of 52 segments in 4 ring courses (2.3 m across), 4 mobile manipulators around it (paper Sec. V-A)"
building: well
supply:
  spiral: {base_radius: 3.0, radial_step: 0.03, gap: 0.1, orientation: upright}   # segments standing as in the well
robots:
  - type: mobile_manipulator
    count: 4
    name: mm
    # outside the ring (outer radius 1.15 m), inside the supply (from 2.75 m)
    ring: {radius: 1.95, start_angle: 0.7853981633974483, facing: centre}
