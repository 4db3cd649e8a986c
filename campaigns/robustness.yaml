# The fault campaign `tnapf-sim campaign` runs by default: each fault on its own, swept from none
# to severe, on the corridor and the three harder worlds, with the three Table 3 planners.
# (4 worlds x 40 severities + the corridor's 3 door settings) x 5 seeds = 815 runs, every
# planner in each: about 50 minutes on 2 workers. Narrow it with --worlds, --only and --seeds.
experiment: campaign
worlds: [corridor, u_trap, warehouse, maze]
planners: [global_planner, tnapf, astar]
seeds: {count: 5}
config: {navigation: {planning_repeats: 1}}
faults:
  lidar_dropout: {set: lidar.dropout, values: [0.0, 0.2, 0.4, 0.6, 0.8, 0.9]}
  lidar_noise: {set: lidar.noise_scale, values: [1.0, 2.0, 4.0, 8.0, 16.0]}
  spurious_returns: {set: lidar.spurious_rate, values: [0.0, 0.02, 0.05, 0.1, 0.2]}
  lidar_latency_s: {set: lidar.latency_s, values: [0.0, 0.1, 0.2, 0.4, 0.8]}
  lidar_yaw_offset_deg: {set: lidar.yaw_offset_deg, values: [0.0, 1.0, 2.0, 5.0, 10.0]}
  # a slippery patch a third of the way along each drive's path; severity: 1 - traction
  wheel_slip:
    base: {wheels: {slip_patches: [{on_path: 0.33, radius: 0.5, traction: 1.0}]}}
    set: wheels.slip_patches.0.traction
    values: [1.0, 0.5, 0.2, 0.1, 0.05]
    severity: [0.0, 0.5, 0.8, 0.9, 0.95]
  odometry_yaw_drift_deg_per_m: {set: odometry.yaw_drift_deg_per_m, values: [0.0, 2.0, 5.0, 10.0, 20.0]}
  # a box dropped halfway along the path 2 s into the drive; severity: its side (m)
  box_on_path:
    base: {events: [{at_s: 2.0, add_box: {on_path: 0.5, size: [0.2, 0.2]}}]}
    set: events.0.add_box.size
    values: [[0.2, 0.2], [0.4, 0.4], [0.6, 0.6], [0.8, 0.8]]
    severity: [0.2, 0.4, 0.6, 0.8]
  # the corridor's doors closing 1 s into the drive; severity: how many (two close every route)
  doors_closed:
    worlds: [corridor]
    set: events
    values:
      - []
      - [{at_s: 1.0, close: door_west}]
      - [{at_s: 1.0, close: door_west}, {at_s: 1.0, close: door_south}]
    severity: [0, 1, 2]
