# A small maze: a 4 m x 3 m room split by three 0.1 m walls into four 1 m lanes joined alternately
# at the top and at the bottom, so the only way from start to goal winds through all of them
# (about 11 m against 3.6 m in a straight line). Every turn is a 1 m gap, wide enough for the
# inflated robot (0.85 m).
name: maze
description: a 4 m x 3 m serpentine maze of four 1 m lanes
bounds: {x: [0.0, 4.0], y: [0.0, 3.0]}

walls:
  - {points: [[0.05, 0.05], [3.95, 0.05], [3.95, 2.95], [0.05, 2.95]], closed: true, thickness: 0.1, height: 1.0}
  - {points: [[1.0, 0.05], [1.0, 2.0]], thickness: 0.1, height: 1.0}
  - {points: [[2.0, 1.0], [2.0, 2.95]], thickness: 0.1, height: 1.0}
  - {points: [[3.0, 0.05], [3.0, 2.0]], thickness: 0.1, height: 1.0}

start: {x: 0.5, y: 0.5, yaw: 1.5708}
goal: {x: 3.5, y: 0.5, yaw: -1.5708}

# Down the middle of every lane, turning in the gaps.
mapping_route:
  - [0.5, 0.5]
  - [0.5, 2.5]
  - [1.5, 2.5]
  - [1.5, 0.5]
  - [2.5, 0.5]
  - [2.5, 2.5]
  - [3.5, 2.5]
  - [3.5, 0.5]
