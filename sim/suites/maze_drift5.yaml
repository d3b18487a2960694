# The maze suite's worlds with odometry drift raised to 5 % (issue 6: the maze targets must hold
# under drift), default tree only (the baselines do not use the pose estimate for solving).
# About 15 minutes on 2 cores.
name: maze_drift5
trees: [maze]
seeds: 1
sim:
  odometry: {distance_scale_error: 0.05, heading_scale_error: 0.025, heading_drift_rad_per_m: 0.01}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds:
  - maze_simple
  - maze_island
  - maze_dynamic
  - maze_door_shortcut
  - generate: {kind: maze, count: 100, seed: 1}
