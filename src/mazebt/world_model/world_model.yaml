# The world model the supervisor keeps (mazebt.world_model.model).

localisation: true    # EKF on wall landmarks (localisation.yaml); false: compass-held dead reckoning
compass_gain: 1.0     # without localisation: share of the compass's heading correction per tick
fix_sigma_m: 0.05     # with localisation: a pose this certain (1 sigma) counts as a confident fix
                      # for the junction graph's merge gates [m]
occupancy: true      # keep an occupancy grid (occupancy.yaml) for trees that read it
occupancy_every: 2    # fold every n-th scan into it (5 Hz is plenty for a map; halves its cost)
door_merge_m: 0.6     # a door candidate seen this close to a known one is the same door [m]
door_search_every: 5  # look for door-sized dead ends every n-th scan the grid takes (1 Hz);
                      # a search's four directions run on four ticks that fold in no scan
door_search_radius_m: 2.0  # ... within this of the robot, to bound the cost [m] (3.0 gave the same
                           # exits, 199 of 200 over two seeds, searching 2.25 x the area)
door_search_full_every: 5  # ... and every n-th search over all the grid has seen: a door seen
                           # only from afar (a long corridor ending in it) is a candidate too
door_stand_m: 0.40    # a door candidate's stand point is this far in front of its end wall [m]
door_open_share: 0.7  # a candidate's end wall seen through along this share of its middle 0.5 m
                      # (of the occupied cells in view, 8 at least) has opened, whoever asked:
                      # its cells turn free at once and the node's door opening is EXPLORED
                      # (0: off; only the door wait notices a door opening)
door_watch_m: 3.0     # ... watched within this of the robot [m]
door_watch_deg: 50.0  # ... and from within this of the wall's normal: at a grazing angle beams
                      # pass beside a wall's cells (gen_maze_92 saw a corner pocket "open"
                      # from 3.7 m along the outer wall) [deg]
door_side_seen: 0.3   # of a grid pocket's side wall, this share must be seen occupied (vision.yaml's
                      # door.wall_seen_fraction is the share that must not be seen free)
door_wall_gap_m: 0.15 # a pocket's end wall may be unknown this far (a door seen once, from afar) [m]
vision_doors_every: 5  # every n-th scan, vision's door candidate ahead also becomes a door
                      # node (0: only the grid's pockets do). Reading it runs vision's junction
                      # analysis (0.35 ms). Never: 197 of 200 generated exits (two seeds) against
                      # 199; vision finds gen_maze_70's door first
