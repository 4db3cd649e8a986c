# A 5 m x 4 m room with a U-shaped obstacle whose mouth faces the start: the straight line from
# start to goal runs into the U. A planner that follows the line (or an attractive potential)
# walks into the trap; the paper's obstacle processing fills the U's bounding rectangle, so
# TNAPF goes round it (the paper's concave-trap claim, shown in tests/planning).
name: u_trap
description: a room with a U-shaped obstacle opening towards the start, across the line to the goal
bounds: {x: [0.0, 5.0], y: [0.0, 4.0]}

walls:
  - {points: [[0.05, 0.05], [4.95, 0.05], [4.95, 3.95], [0.05, 3.95]], closed: true, thickness: 0.1, height: 1.0}

obstacles:
  # the U: 1.3 m deep, 1.8 m tall, 0.2 m thick, open towards -x
  - type: polygon
    name: u_shape
    height: 0.8
    vertices: [[1.8, 1.1], [3.1, 1.1], [3.1, 2.9], [1.8, 2.9], [1.8, 2.7], [2.9, 2.7], [2.9, 1.3], [1.8, 1.3]]

start: {x: 0.7, y: 2.0, yaw: 0.0}
goal: {x: 4.3, y: 2.0, yaw: 0.0}

# Round the room, 0.3 m or more from anything solid.
mapping_route:
  - [0.7, 2.0]
  - [0.6, 0.5]
  - [4.4, 0.5]
  - [4.4, 3.5]
  - [0.6, 3.5]
  - [0.7, 2.0]
