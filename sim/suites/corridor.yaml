# The corridor challenge (issue 4): every shipped corridor world and 20 generated ones, laser
# noise 0.01 to 0.02 m and odometry drift on.
name: corridor
trees: [corridor]
seeds: 1
sim:
  odometry: {distance_scale_error: 0.02, heading_drift_rad_per_m: 0.003}
vary:
  laser.noise_sigma: [0.01, 0.02]
worlds:
  - corridor_left
  - corridor_left_far
  - corridor_left_wide
  - corridor_right_narrow
  - corridor_right_near
  - corridor_right_skewed
  - generate: {kind: corridor, count: 20, seed: 1}
