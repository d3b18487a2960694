# Localisation and wall-map defaults (EKF on wall landmarks). Explained in docs/localisation.md.
# Copy this file and pass it to load_localisation_config(path) to change them.

initial:
  sigma_xy: 0.001          # start pose uncertainty [m]: the map frame is the start pose
  sigma_theta: 0.001       # [rad]

process_noise:             # odometry increment noise, scaled by the motion of each step
  distance_fraction: 0.08  # 1-sigma error along the motion per metre driven (5 % scale error,
                           # with margin: the drift is systematic, not white; see docs)
  lateral_fraction: 0.02   # 1-sigma sideways error per metre driven
  distance_random_walk: 0.01  # random-walk part [m/sqrt(m)]: variance grows with distance
  heading_per_rad: 0.05    # heading error per radian turned (heading scale error)
  heading_per_m: 0.04      # heading error per metre driven [rad/m] (heading drift, with margin)
  floor_m: 0.0002          # per-step floor on the position sigmas [m] (unmodelled slip)
  floor_rad: 0.0002        # per-step floor on the heading sigma [rad]

odometry:
  max_step_m: 0.5          # an increment longer than this between two ticks is a glitch: skipped
  max_step_rad: 0.8        # same for the heading increment [rad]

measurement:
  min_sigma_alpha: 0.0005  # floor on a landmark's angle sigma [rad]
  min_sigma_p: 0.001       # floor on a landmark's distance sigma [m]
  sigma_scale: 1.5         # landmark sigmas are multiplied by this (a fit's own is ~25 % optimistic)
  min_length_m: 0.2        # shorter observed extents are not used at all
  update_gate_chi2: 13.8   # innovation gate at update time (chi^2, 2 dof, 99.9 %)
  relock_after_ticks: 5    # this many ticks with doubtful landmarks >= matching ones: lost...
  relock_sigma_xy: 0.05    # ...and this much position uncertainty is added [m]
  relock_sigma_theta: 0.02 # ...and heading uncertainty [rad]

map:
  gate_chi2: 9.21          # association gate on the Mahalanobis d^2 (chi^2, 2 dof, 99 %)
  max_angle_rad: 0.2       # hard limit on the angle difference of an association
  max_offset_m: 0.25       # hard limit on the offset difference (a parallel wall 0.5 m away stays apart)
  max_gap_m: 0.3           # largest gap along a wall to an observation (less than a doorway)
  min_new_length_m: 0.3    # shortest observed extent that founds a new wall [m]
  min_sigma_alpha: 0.0001  # covariance floor of a mapped wall's angle [rad] (small: an old,
  min_sigma_r: 0.0003      # often seen wall anchors the map; a large floor lets drift leak in) [m]
  learn: true              # add and refine walls (false: localise on a given map only)
