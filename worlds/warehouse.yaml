# A cluttered warehouse: a 7 m x 6 m hall with rows of shelves of uneven length and a few pallets
# and a column, with 0.7 m aisles between the rows (0.2 m of room either side of the robot, no
# free cell left on the 0.1 m planning grid once the shelves are inflated by 0.25 m: the planners
# must go round the rows, through the cross aisle or the open ends).
name: warehouse
description: a 7 m x 6 m hall with uneven shelf rows, 0.7 m aisles, pallets and a column
bounds: {x: [0.0, 7.0], y: [0.0, 6.0]}

walls:
  - {points: [[0.05, 0.05], [6.95, 0.05], [6.95, 5.95], [0.05, 5.95]], closed: true, thickness: 0.1, height: 1.5}

obstacles:
  # row A (y 1.3-1.8)
  - {type: box, name: shelf_a1, center: [2.3, 1.55], size: [2.6, 0.5], height: 1.2}
  - {type: box, name: shelf_a2, center: [4.9, 1.55], size: [1.8, 0.5], height: 1.2}
  # row B (y 2.5-3.0), split by a cross aisle at x 3.2-4.2
  - {type: box, name: shelf_b1, center: [2.1, 2.75], size: [2.2, 0.5], height: 1.2}
  - {type: box, name: shelf_b2, center: [5.0, 2.75], size: [1.6, 0.5], height: 1.2}
  # row C (y 3.7-4.2), shorter and set to the right
  - {type: box, name: shelf_c1, center: [4.0, 3.95], size: [3.2, 0.5], height: 1.2}
  # pallets and a column in the open floor
  - {type: box, name: pallet_a, center: [1.3, 4.6], size: [0.8, 0.6], yaw: 0.35, height: 0.4}
  - {type: box, name: pallet_b, center: [2.1, 4.7], size: [0.6, 0.6], height: 0.4}
  - {type: cylinder, name: column, center: [3.0, 5.0], radius: 0.15, height: 1.5}

start: {x: 0.5, y: 0.5, yaw: 0.0}
goal: {x: 6.3, y: 5.3, yaw: 1.5708}

# Round the hall, then once through the middle aisle; 0.3 m or more from anything solid.
mapping_route:
  - [0.5, 0.5]
  - [6.45, 0.5]
  - [6.45, 5.45]
  - [0.5, 5.45]
  - [0.5, 2.15]
  - [5.6, 2.15]
