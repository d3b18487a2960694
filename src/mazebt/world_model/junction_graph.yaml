# Defaults of the semantic world model (mazebt.world_model.junction_graph).
# Copy this file and pass it to load_graph_config() to change them.

merge:
  # An observed junction merges into a known node when it lies within the gate
  #   r_obs  = radius_m + drift_fraction * s + range_fraction * d
  #   gate   = min(radius_max_m, sqrt(r_obs^2 + r_node^2))
  # (s: odometry distance since the last confident fix [m]; d: how far ahead the junction was
  # seen [m]; r_node: the node's own radius, which shrinks as observations are fused) and its
  # signature (the set of world-direction openings) differs in at most signature_tolerance
  # directions.
  radius_m: 0.30            # a junction's centre is found to about a corridor half-width [m]
  drift_fraction: 0.03      # odometry drift of a few percent of distance travelled [m/m]
  range_fraction: 0.05      # a junction seen far ahead is placed less precisely [m/m]
  radius_max_m: 1.20        # never merge farther than this: neighbouring junctions are ~1 m apart
  signature_tolerance: 1    # openings an observation may miss (side openings seen from far)
  same_place_m: 0.0         # closer than this is the same node whatever the openings say
                            # (0: off; 0.25 lost maze_island seed 0 in a full run, 2026-12-13)

draw:
  tick_m: 0.25              # length of the opening ticks drawn around a node [m]
