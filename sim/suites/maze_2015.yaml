# The 2015 final maze over 20 seeds (issue 5's first target), noise and drift on.
name: maze_2015
trees: [maze]
seeds: 20
sim:
  odometry: {distance_scale_error: 0.02, heading_drift_rad_per_m: 0.003}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds: [maze_2015]
