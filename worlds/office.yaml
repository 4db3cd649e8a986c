# A 6 m x 5 m open-plan office: no corridors, but desks, chairs, an L-shaped corner desk, shelves
# and a partition wall with a doorway. Unlike the corridor, many small obstacles stand in the
# open, so paths weave between them and the straight line to the goal crosses several.
name: office
description: open-plan office with desks, chairs, an L-shaped desk, shelves and a partition with a door
bounds: {x: [0.0, 6.0], y: [0.0, 5.0]}

walls:
  - {points: [[0.05, 0.05], [5.95, 0.05], [5.95, 4.95], [0.05, 4.95]], closed: true, thickness: 0.1, height: 1.0}
  # partition across the room, with a 1.0 m doorway between x = 2.6 and 3.6
  - {points: [[0.1, 2.6], [2.6, 2.6]], thickness: 0.08, height: 1.0}
  - {points: [[3.6, 2.6], [4.6, 2.6]], thickness: 0.08, height: 1.0}

obstacles:
  # two desks in the lower half, each with a chair
  - {type: box, name: desk_a, center: [1.4, 1.1], size: [1.2, 0.6], height: 0.75}
  - {type: cylinder, name: chair_a, center: [1.4, 0.45], radius: 0.2, height: 0.5}
  - {type: box, name: desk_b, center: [3.6, 1.0], size: [1.2, 0.6], yaw: 0.3, height: 0.75}
  - {type: cylinder, name: chair_b, center: [3.75, 0.3], radius: 0.18, height: 0.5}
  # shelves along the right wall
  - {type: box, name: shelf, center: [5.65, 1.0], size: [0.5, 1.2], height: 1.0}
  # an L-shaped corner desk in the upper left (concave)
  - type: polygon
    name: corner_desk
    height: 0.75
    vertices: [[0.1, 3.3], [1.6, 3.3], [1.6, 3.9], [0.8, 3.9], [0.8, 4.9], [0.1, 4.9]]
  # a meeting table and a plant in the upper half
  - {type: box, name: meeting_table, center: [3.3, 3.8], size: [1.4, 0.8], height: 0.75}
  - {type: cylinder, name: plant, center: [5.2, 3.3], radius: 0.25, height: 0.9}
  # a printer stand with an irregular outline near the doorway
  - type: polygon
    name: printer
    height: 0.9
    vertices: [[4.9, 2.0], [5.3, 2.1], [5.2, 2.5], [4.8, 2.4]]

start: {x: 0.6, y: 1.9, yaw: 0.0}
goal: {x: 1.8, y: 4.4, yaw: 1.5708}

# An operator's mapping drive: round the desks in the lower half, through the door, round the
# meeting table in the upper half and back; every leg keeps 0.3 m between the robot centre and
# anything solid.
mapping_route:
  - [0.6, 1.95]
  - [2.45, 1.95]
  - [2.45, 0.5]
  - [2.45, 1.95]
  - [4.4, 2.0]
  - [4.8, 1.2]
  - [4.4, 2.0]
  - [3.1, 2.0]
  - [3.1, 3.0]
  - [4.6, 3.0]
  - [4.6, 4.55]
  - [2.0, 4.55]
  - [2.0, 3.0]
  - [3.1, 3.0]
  - [3.1, 2.0]
  - [0.6, 1.95]
