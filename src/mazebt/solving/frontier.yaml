# Defaults of the frontier solver (mazebt.solving.frontier), which plans on the occupancy grid.
# A tree's `explore` leaf may override door_cost_m.

clearance_min_m: 0.13     # cells nearer a wall than this are not driven through: half the body's
                          # short side (0.1 m, driving sideways) plus a margin for map smear [m]
clearance_pref_m: 0.40    # paths keep at least this far from walls where there is room [m]
narrow_cost: 2.0          # a step at clearance_min costs (1 + narrow_cost) times its length
coarsen: 2                # plan on 2 x 2 blocks of grid cells (10 cm): a quarter of the work
min_frontier_cells: 1     # smaller frontier groups (grid cells) are not worth a drive: 1 keeps
                          # every one (a corridor seen at a grazing angle may show only one)
max_hole_cells: 12        # unknown islands up to this size (0.03 m^2) are gaps between beams;
                          # larger ones may be the shadow of a wall end, worth a look
heading_cost_m: 1.0       # turning round to reach a frontier costs this much extra [m]
keep_goal_m: 1.0          # the frontier already aimed at gets this bonus: no dithering [m]
keep_goal_radius_m: 1.0   # ... every frontier group with a cell this near the last goal [m]
door_cost_m: 1.0          # a door candidate competes with frontiers at this extra cost [m]: a try
                          # costs about 4 s (stop, ask, 3 s wait) but a candidate passed by and
                          # tried later costs the way back; 3 m: 2.4 +- 1.4 % slower (two seeds,
                          # docs/solving.md "Session 6"), 6 m made it too late
door_known_cost_m: 20.0   # ... plus this times the fraction of the strip behind its end wall
                          # already seen: a door onto known space leads nowhere new, try it last [m]
door_beyond_m: 1.0        # depth of that strip [m]
door_enclosed_bonus_m: 10.0  # a door candidate whose strip reaches unknown space walled in on every
                          # side (inside the outline, not bordered by the free space the robot
                          # can reach: every place of a maze is reachable, so it lies behind a
                          # door) costs this much less [m]
door_enclosed_min_m2: 0.5 # ... when that walled-in unknown is at least this large [m^2]
door_enclosed_gap_m: 0.2  # ... and holes in walls up to this wide count as wall: beams grazing a
                          # wall leave holes in it, and a frontier in one opened the unknown [m]
outline_side_seen: 0.5    # a side of the outline (the box of the walls seen) less than this
                          # fraction wall is not taken for the outer wall: walled-in unknown
                          # reaching it may go on beyond it, a candidate facing it is inside [0..1]
door_outside_cost_m: 5.0  # a door candidate whose end wall is the outer wall costs this much more:
                          # a door leads on inside the maze. Modest, since a long inner wall at the
                          # edge of what was seen looks the same (gen_maze_42; 20 m lost more) [m]
door_outside_wall_m: 2.0  # ... when its end wall is part of one straight wall along that side at
                          # least this long: inner walls in line at the edge of what was seen
                          # leave gaps between them, the outer wall runs on [m]
inner_unknown_cost_m: 3.0 # a frontier group whose unknown side lies inside the outline, reaching
                          # none of its edges (a shadow behind a wall end, a corner, a room walled
                          # round), costs this much more: the maze's unexplored part reaches the
                          # outline [m]
near_side_cost_m: 10.0    # once a door has opened, frontiers and door candidates on its near side
                          # (not reached through it) cost this much extra [m]: the course's one
                          # door leads on; exploring the near side first cost half the time of
                          # the slow runs (gen_maze_73: door open at 23 s, 146 s more); 0: off
outside_bonus_m: 10.0     # a frontier group reaching outside the box of the occupied cells costs
                          # this much less [m]: free space beyond every wall seen was seen through
                          # the exit (occupancy.yaml no_return_run); 0: off
outside_margin_m: 0.30    # ... that far outside it [m]
outside_out_m: 0.55       # the path to such a group's frontier goes on straight out, to this far
                          # beyond the box's side nearest it: stopped at the frontier, half out
                          # of the maze, the robot gave the goal up and went back in (gen_maze_69,
                          # 51, 39 at a5b997d: 20 to 30 m more each) [m]; 0: off
outside_reach_m: 0.50     # ... when the frontier lies at most this far inside that side [m]
outward_bias: 0.5         # targets get this much cheaper per metre they lie from the start (the
                          # grid's centre) [m/m]: the exit is on the maze's boundary, far from the
                          # start (the graph explorer's outward_bias, docs/solving.md); 0: off.
                          # 1 was quicker (two seeds: median 2.10, p90 4.44 against 2.19, 5.05)
                          # but its paths met a turn the safety guard let into a wall at 5 %
                          # drift (gen_maze_99 seed 1). With the guard fixed (session 7): no
                          # gain run for run (1.011 +- 0.019, p90 4.19 -> 4.33): still 0.5
start_search_m: 0.40      # the robot's cell is too near a wall: start from the nearest free one [m]
path_step_m: 0.20         # path points are about this far apart [m]
avoid_m: 0.5              # a goal the robot got stuck on keeps frontiers this near out of the plan [m]
