# TNAPF's three-neighbour search with the paper's Manhattan H and with the octile one, against the
# paper's A* (ROS global_planner) and the optimal A*, on two worlds over 20 seeds: 80 jobs.
experiment: navigation
worlds: [corridor, office]
planners: [global_planner, tnapf, astar]
seeds: {start: 0, count: 20}
planner_options:
  tnapf: {heuristic: [manhattan, octile]}
config: {}
faults: {}
