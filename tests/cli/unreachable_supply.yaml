# only a crane, which cannot pick parts off the floor
format: 1
building: wall
robots:
  - type: tower_crane
    poses: [{name: crane, x: 0.0, y: 2.0}]
