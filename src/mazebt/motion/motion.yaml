# Motion-skill parameters (the gains that differ between simulator and a real base are in the
# robot configuration's `gains`; these are properties of the skills themselves).

corridor:
  speed: 0.5              # cruising speed along a corridor [m/s]
  slow_distance: 0.8      # start slowing when a wall ahead is closer than this [m]
  stop_distance: 0.35     # distance ahead at which the forward speed reaches zero [m]
  max_misalignment: 0.35  # above this |e_z| [rad] drive slowly and mostly rotate

turn:
  speed: 0.5              # path speed through a turn [m/s]
  depth: 0.45             # how far past the side corridor's mouth the turn ends [m]
  min_radius: 0.15        # smallest arc radius [m]
  done_tolerance: 0.05    # position error that counts as arrived [m]
  align_distance: 0.2     # the arc ends this far before the side corridor's mouth [m]
  handover_heading: 0.08  # after the arc, within this heading error [rad] corridor following takes over
  corner_margin: 0.12     # the footprint keeps this far from the inside corner along the path [m]

turn_around:
  tolerance: 0.05         # heading error that counts as done [rad]
  clearance: 0.05         # while turning, edge away from walls nearer than half-diagonal + this [m]

path:                     # following a planned path (the frontier solver's)
  speed: 0.5              # cruising speed [m/s]
  lookahead: 0.45         # the carrot: the path point this far ahead is steered at [m]
  lookahead_narrow: 0.20  # ... where the path is narrow (see sideways_below): hug its centre [m]
  corner_speed: 0.25      # speed where the path turns by corner_angle or more [m/s]
  corner_angle: 1.5       # [rad]: a right-angle bend
  decel: 0.6              # planned deceleration toward the goal and into bends [m/s^2]
  goal_tolerance: 0.10    # within this of the path's end the path is done [m]
  turn_first: 1.75        # carrot more than this off the heading [rad] (100 deg, the laser sees
                          # 115 deg either side): turn on the spot before driving on
  sideways_below: 0.27    # wall clearance along the path below this [m] (the 0.2 m half width
                          # plus a margin): drive short side first, facing across the path
  narrow_lead: 0.35       # ... leaning this far toward the way on [rad] (less where the body
                          # would not fit, see narrow_lead_margin; 0: square across). Square
                          # across, the carrot sat at 90 deg where the speed drops toward the
                          # field of view's edge: 12 % of the suite's time crept or spot-turned
  narrow_lead_margin: 0.06  # the leaning body's reach across the path stays this far within the
                          # path's clearance [m] (the planner's 0.16 m less the 0.1 m half side)

safety:
  margin: 0.03            # clearance the footprint must keep from every laser point [m]
  horizon: 0.45           # look-ahead of the predicted sweep [s]: 0.225 m at 0.5 m/s, more than the
                          # 0.125 m braking distance at 1 m/s^2 plus one tick of latency
  steps: 6                # poses checked along the sweep
  blind_bearing: 1.85     # never translate toward a bearing beyond this [rad]: the laser sees
                          # +-2.0, and what lies behind may never have been seen at all
  blind_project_rad: 0.5  # a translation at most this far past blind_bearing [rad] is projected
                          # onto it (the part along the limit, >= cos 0.5 = 88 % of it, is kept)
                          # instead of dropped; 0: drop every one. Dropped, the robot that could
                          # not turn in a narrow place stood still (most requests were < 0.1 rad
                          # past). Farther past (nearly straight back) it is still dropped: 1.3
                          # turned noise in a straight-back request into sideways jitter
  median_beams: 7         # the guard checks each range as the median of this many neighbouring
                          # beams (odd; 1: the raw returns). Raw noise of sigma 0.02 m put
                          # returns inside the margin of a 0.4 m body centred in a 0.5 m
                          # corridor and froze it
  median_keep_m: 0.06     # ... but a return nearer than its median by more than this (3 sigma of
                          # the worst noise) is an edge, a wall's tip: it is checked as it is
  turn_rate_gap: 0.3      # a command this far off the measured turn rate [rad/s] also has its
                          # translation checked at the present rate (the base turns on at its
                          # acceleration limit; scaled by 1, 1/2, 1/4 or stopped)
  covered_turn_halvings: 2  # a turn the guard's covered_turns check refuses is tried at half and a
                          # quarter of its rate before it is dropped (0: dropped at once). Its
                          # 5 cm cells are coarse: in gen_maze_70 turns at 1.2 rad/s were refused
                          # both ways for minutes, 0.35 m from any wall, where 0.3 passed
  blind_covered_speed: 0.1  # with the guard's covered_turns on, a translation toward the blind cone
                          # (past blind_bearing) is still let through this slowly [m/s] when the
                          # footprint's outline stays in covered space (where the robot came
                          # from); 0: never. Wedged nose-first in a gap (gen_maze_76), backing
                          # out was the only clear move
