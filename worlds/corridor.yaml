# A 5.5 m x 6 m stretch of laboratory corridor, after the paper's Figures 14-16: a ring of
# corridors 1.45-1.55 m wide around a block of closed rooms, with furniture in the corridors.
# The robot starts in the lower-left corner of the ring; the goal is in the upper right, behind the
# rooms, so the straight line to it crosses them and every planner must go round.
name: corridor
description: lab corridor ring around closed rooms, with a pillar, a cabinet, an irregular bench and a U-shaped shelf
bounds: {x: [0.0, 5.5], y: [0.0, 6.0]}

walls:
  # outer walls; their inner faces are at x = 0.1 / 5.4 and y = 0.1 / 5.9
  - {points: [[0.05, 0.05], [5.45, 0.05], [5.45, 5.95], [0.05, 5.95]], closed: true, thickness: 0.1, height: 0.8}
  # the block of rooms in the middle; its outer faces are at x = 1.65 / 3.95 and y = 1.65 / 4.35
  - {points: [[1.7, 1.7], [3.9, 1.7], [3.9, 4.3], [1.7, 4.3]], closed: true, thickness: 0.1, height: 0.8}
  # the wall between the two rooms
  - {points: [[1.75, 3.0], [3.85, 3.0]], thickness: 0.1, height: 0.8}

obstacles:
  # a pillar in the left corridor
  - {type: cylinder, name: pillar, center: [0.55, 3.2], radius: 0.15, height: 0.8}
  # a cabinet against the outer wall of the bottom corridor
  - {type: box, name: cabinet, center: [2.6, 0.35], size: [0.8, 0.5], height: 0.6}
  # an irregular bench against the top wall
  - type: polygon
    name: bench
    height: 0.6
    vertices: [[2.2, 5.9], [2.35, 5.45], [2.75, 5.3], [3.2, 5.4], [3.45, 5.9]]
  # a U-shaped shelf against the right wall, open downwards: a concave trap for anything that
  # comes up the right corridor hugging the wall
  - type: polygon
    name: u_shelf
    height: 0.6
    vertices: [[4.75, 2.6], [4.85, 2.6], [4.85, 3.4], [5.3, 3.4], [5.3, 2.6], [5.4, 2.6],
               [5.4, 3.5], [4.75, 3.5]]

start: {x: 1.0, y: 1.05, yaw: 1.5708}
goal: {x: 4.6, y: 4.95, yaw: 0.0}

# An operator's mapping drive: once round the ring and back to the start, so the loop closes;
# every leg keeps 0.3 m between the robot centre and anything solid.
mapping_route:
  - [1.1, 1.05]
  - [1.1, 4.85]
  - [4.35, 4.85]
  - [4.35, 1.05]
  - [1.1, 1.05]

# Two doorways, open unless a fault event closes them (`close: door_west`): one across the left
# corridor and one across the bottom corridor, both within 1.5 m of the start. Closing one leaves
# the way round the other side; closing both leaves no route to the goal.
doors:
  - {name: door_west, points: [[0.1, 2.0], [1.65, 2.0]], thickness: 0.05, height: 0.8}
  - {name: door_south, points: [[2.0, 0.1], [2.0, 1.65]], thickness: 0.05, height: 0.8}
