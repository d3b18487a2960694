# Maze solving (issue 5): the hand-made mazes and 100 generated mazes (loops, one door, open
# spaces) with laser noise and odometry drift on; the default tree against the two baselines.
# The 2015 maze over 20 seeds is sim/suites/maze_2015.yaml. About 45 minutes on 2 cores:
# sim/suites/maze_quick.yaml is the short version.
name: maze
trees: [maze, wall_follower, tremaux]
seeds: 1
sim:
  odometry: {distance_scale_error: 0.02, heading_drift_rad_per_m: 0.003}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds:
  - maze_simple
  - maze_island
  - maze_dynamic
  - maze_door_shortcut
  - generate: {kind: maze, count: 100, seed: 1}
