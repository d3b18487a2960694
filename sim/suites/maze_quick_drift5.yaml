# maze_quick with odometry drift raised to 5 % (issue 6: localisation under drift).
name: maze_quick_drift5
trees: [maze]
seeds: 1
sim:
  odometry: {distance_scale_error: 0.05, heading_scale_error: 0.025, heading_drift_rad_per_m: 0.01}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds:
  - maze_simple
  - maze_dynamic
  - maze_door_shortcut
  - generate: {kind: maze, count: 12, seed: 1, rows: 4, cols: 4}
