# Laser-vision parameters (defaults). Copy this file and pass it to load_vision_config() to change
# them. Lengths in metres, angles in degrees (converted to radians when loaded).

scan:
  dropout_neighbours: 2     # an invalid beam with a valid one within this many beams is a dropout:
                            # it is filled with its nearest valid neighbours' smaller range
  min_points: 20            # fewer valid points than this: TOO_FEW_POINTS, nothing is analysed

compass:
  world_angle_deg: 90.0     # walls cross at multiples of this angle
  trust_half_m: 2.5         # half side of the robot-aligned square whose points vote
  angle_step_deg: 3.0       # Hough resolution in alpha (the peak is refined by a line fit)
  vote_stride: 4            # every n-th point votes (the coarse peak needs no more; fits use all)
  p_step_m: 0.03            # Hough resolution in p
  min_points: 30            # fewer points in the trust area: TOO_FEW_POINTS
  min_line_points: 25       # the strongest Hough cell needs this many votes (each weighs its
                            # range in metres, so ~0.1 m of wall at 1 m), else NO_STRONG_LINE
  inlier_m: 0.04            # points this close to a peak line refine it (total least squares)
  min_line_length_m: 0.3    # lines shorter than this do not refine the angle
  max_lines: 4              # lines averaged in the refinement
  large_misalignment_deg: 25.0  # |e_z| above this: LARGE_MISALIGNMENT (folding becomes ambiguous)
  track_half_deg: 12.0      # tracking (the supervisor's Vision): the Hough search covers only
                            # this far either side of the last scan's e_z; the base turns at
                            # most 1.2 rad/s x 0.1 s = 6.9 deg a scan (45 or more: no tracking)
  track_full_every: 10      # ... and every n-th scan, or when the band has no wall, searches all
  track_odometry: true      # given odometry, a tracked scan skips the Hough vote: the walls are
                            # fit at the last e_z less the heading odometry turned since (a few
                            # hundredths of a degree off), and searched for as above if none is

minimap:
  cell_m: 0.05              # x-y accuracy of the world-aligned grid
  behind_m: 1.0             # grid extent behind the robot
  ahead_m: 3.2              # grid extent ahead: reach (1.5) + the widest side path (1.5) + margin,
                            # so a side path within reach shows its far wall on the grid
  half_width_m: 2.5         # grid extent to each side
  free_margin_m: 0.04       # a cell is free when its centre is this much short of the beam's hit

junction:
  # The box that must fit into a side path: the footprint is 0.2 m (x) by 0.4 m (y); turning
  # into a side path puts the robot's 0.4 m side along the mouth. 0.35 m is that width less one
  # minimap cell of quantisation; 0.20 m is the robot's length (the depth it needs beyond the wall).
  # null: derive both from the robot configuration's footprint the same way.
  box_along_m: 0.35         # opening width along the corridor that the box needs
  box_depth_m: 0.20         # depth into the side path beyond the corridor wall
  side_depth_m: 0.50        # nothing occupied this far beyond the wall line (the narrowest
                            # corridor): a wall stepping out by less is a widening, no way out
  close_across_m: 0.15      # a side path ends in a wall back at the wall line or one seen
                            # across at least this much of the box; a run ended otherwise (by a
                            # wall that stepped out, seen past its shadow) is no side path
  reach_m: 1.5              # decision points farther ahead than this are not reported
  wall_min_m: 0.25          # a row of occupied cells this long beside the robot is a corridor wall
  wall_window_m: [-0.6, 1.8]  # x range (aligned frame) where corridor walls are looked for
  mouth_offset_m: 0.10      # the box starts this far beyond the wall line (clear of its noise)
  seen_min_m: 0.10          # of an opening's columns (nothing occupied), this much must be seen
                            # free beyond the mouth (the rest may be shadowed or too far to see)
  front_min_m: 0.40         # FRONT: the box runs free this far (two box depths) past the junction's
                            # far edge (the far side of its side openings)
  front_width_m: 0.25       # width of the band tested ahead: less than the robot's 0.4 m, since the
                            # noisy walls of a 0.5 m corridor leave only ~0.3 m of seen-free cells
  front_lateral_m: 0.25     # the band ahead may lie at most this far to either side of the robot's
                            # line (the shift of a corridor that continues jogged by up to 0.2 m);
                            # a path ahead that starts farther out (beside a pillar or the far
                            # wall of a crossing area) is reached by a turn, so it is no FRONT
  group_gap_m: 0.30         # left and right openings this close along x form one junction
  max_corridor_m: 1.5       # the widest corridor (course rules)
  open_space_m: 1.7         # a free square of this side (wider than any corridor) is open space
  open_space_free_fraction: 0.9  # fraction of the square that must be seen free (none occupied)
  dead_end_stop_m: 0.30     # a dead end's decision point is this far short of its end wall

door:
  end_wall_min_m: 0.5       # course rule: a door's end wall is 0.5 to 1.5 m long
  end_wall_max_m: 1.5
  side_wall_min_m: 0.3      # course rule: side walls of at least 0.3 m
  wall_seen_fraction: 0.6   # of the grid rows along those side walls, this fraction must show the
                            # wall (occupied) on both sides; the rest may be noise or dropouts
  tolerance_m: 0.1          # measurement tolerance on those lengths

exit:
  range_m: 2.5              # returns nearer than this count as "something around"
  max_fraction: 0.03        # at most this fraction of beams may return nearer: the robot is out

centring:
  window_m: [0.0, 1.0]      # x range ahead whose wall points give the left and right bounds
  band_m: 0.06              # points this close to a wall's line count for it

landmarks:
  method: hough             # split_merge or hough (see docs/vision.md for the measurements)
  min_points: 12            # a wall needs this many supporting points
  min_length_m: 0.20        # and this extent
  split_m: 0.08             # split a chain where a point is farther than this from the chord
                            # (~3 sigma of the worst range noise; smaller splits walls on noise)
  break_m: 0.15             # a range jump larger than this (plus 3 % of range) breaks a chain
  merge_deg: 3.0            # neighbours this close in angle and ...
  merge_m: 0.04             # ... offset are merged
  hough_gap_m: 0.20         # hough: gaps longer than this split a line into walls
  max_lines: 16

way_out:                    # a framed run of beams with no return: the laser looks out of the maze
  min_beams: 12             # shorter runs are dropouts, not openings
  min_width_m: 0.5          # the mouth must be wide enough for the robot (0.4 m) with room
  max_distance_m: 6.0       # farther mouths are ignored (seen past too much unknown maze)
  clear_half_width_m: 0.25  # the straight way to the mouth must be free this far each side [m]
