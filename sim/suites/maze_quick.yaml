# A short maze suite for a quick comparison of the solvers (a few minutes on 2 cores).
name: maze_quick
trees: [maze, junction_explorer, wall_follower, tremaux]
seeds: 1
sim:
  odometry: {distance_scale_error: 0.02, heading_drift_rad_per_m: 0.003}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds:
  - maze_simple
  - maze_dynamic
  - maze_door_shortcut
  - generate: {kind: maze, count: 12, seed: 1, rows: 4, cols: 4}
