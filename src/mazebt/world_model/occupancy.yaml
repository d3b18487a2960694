# Defaults of the occupancy grid (mazebt.world_model.occupancy), the frontier solver's map.
# Copy this file and pass it to load_occupancy_config() to change them.

cell_m: 0.05            # cell side [m]: a tenth of the narrowest corridor
extent_m: 30.0          # the grid is this square, centred at the start [m]: any course maze fits
beam_stride: 2          # use every n-th beam for free space (500 of 1000 leave no gaps at 6 m)
free_range_m: 6.0       # beams clear cells up to this far [m] (their returns count to any range)
no_return_free_m: 2.5   # a beam with no return clears this much of its line [m]
no_return_run: 12       # ... but one of at least this many consecutive beams with no return
                        # (vision's way_out.min_beams: not dropouts) looks out of the maze
                        # through the exit: it clears no_return_run_free_m. Then the outside
                        # beyond the exit is free in the grid from afar, a frontier the solver
                        # can prefer (frontier.yaml outside_bonus_m)
no_return_run_free_m: 6.0  # [m]; no_return_free_m: off
l_hit: 0.9              # log-odds added to the cell a beam ends in
l_free: -0.4            # log-odds added to each cell a beam passes through
l_min: -2.0             # clamps: a cell seen free many times still turns occupied in ~3 scans
l_max: 3.5
occupied_above: 1.0     # log-odds above this: occupied (p > 0.73; one stray hit is not a wall)
free_below: -0.3        # log-odds below this: free (p < 0.43); in between: unknown
