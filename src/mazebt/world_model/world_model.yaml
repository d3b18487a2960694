# The world model the supervisor keeps (mazebt.world_model.model).

localisation: true    # EKF on wall landmarks (localisation.yaml); false: compass-held dead reckoning
compass_gain: 1.0     # without localisation: share of the compass's heading correction per tick
fix_sigma_m: 0.05     # with localisation: a pose this certain (1 sigma) counts as a confident fix
                      # for the junction graph's merge gates [m]
