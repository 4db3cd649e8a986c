# The corridor's robustness floors, 20 seeds each with every planner (60 runs, about 3 minutes
# on 2 workers): `tnapf-sim campaign campaigns/corridor_floors.yaml --out out/floors`.
# - a noisy lidar: a fifth of the beams dropped and twice the range noise, mapping included;
# - a 0.4 m box dropped halfway along the planned path 2 s into each drive;
# - both doors closing 1 s into each drive, which leaves no route to the goal.
experiment: campaign
worlds: [corridor]
planners: [global_planner, tnapf, astar]
seeds: {count: 20}
config: {navigation: {planning_repeats: 1}}
faults:
  dropout_0.2_and_noise_x2: {set: lidar, values: [{dropout: 0.2, noise_scale: 2.0}], severity: [1]}
  box_on_planned_path:
    set: events
    values: [[{at_s: 2.0, add_box: {on_path: 0.5, size: [0.4, 0.4]}}]]
    severity: [0.4]
  only_route_closed:
    set: events
    values: [[{at_s: 1.0, close: door_west}, {at_s: 1.0, close: door_south}]]
    severity: [2]
