# stamp scene (format: resources/scenes/README.md)
format: 1
name: tower
description: "tower of 15 slabs placed strictly in order (1.05 m), 2 mobile manipulators (paper Sec. V-A)"
# 15 slabs 0.40 x 0.20 x 0.07 m, each level turned by 90 deg so that it rests only on the one
# below. Lower than the `tower` generator's 2.4 m tower of 0.16 m blocks (used by handover_tower):
# a mobile manipulator places tool-down up to a tool height of about 1.2 m, and grasps stay fixed
# from pick to place, so the blocks above that height need the crane.
building:
  name: tower
  parts:
    - {name: tower_0, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.035], rpy: [0, 0, 0]}}
    - {name: tower_1, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.105], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_2, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.175], rpy: [0, 0, 0]}}
    - {name: tower_3, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.245], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_4, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.315], rpy: [0, 0, 0]}}
    - {name: tower_5, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.385], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_6, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.455], rpy: [0, 0, 0]}}
    - {name: tower_7, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.525], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_8, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.595], rpy: [0, 0, 0]}}
    - {name: tower_9, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.665], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_10, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.735], rpy: [0, 0, 0]}}
    - {name: tower_11, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.805], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_12, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.875], rpy: [0, 0, 0]}}
    - {name: tower_13, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 0.945], rpy: [0, 0, 1.5707963267948966]}}
    - {name: tower_14, box: [0.40, 0.20, 0.07], goal: {xyz: [0, 0, 1.015], rpy: [0, 0, 0]}}
supply:
  spiral: {base_radius: 3.0, radial_step: 0.05, gap: 0.1}   # from 3 m, as the authors' code lays it
robots:
  - type: mobile_manipulator
    count: 2
    name: mm
    # between the tower and the supply (from 2.8 m), 1.5 m from the tower and 1.5 m apart. The
    # ring holds six: the slabs go up strictly one on the other, one place at a time, and a
    # seventh robot only queues for the goal (tower m = 10, seeds 1-10: median makespan 22.78 s
    # against 22.87 s with all ten on a wider ring, at 0.6x the compute; benchmarks/HISTORY.md,
    # "A tower team of six"); more wait on standby 4.3 m beyond the supply (to 3.7 m), clear of
    # its approaches
    ring: {radius: 1.5, start_angle: 0.0, facing: centre, min_spacing: 1.5, max_radius: 1.5, outer_radius: 8.0}
