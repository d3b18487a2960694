# Defaults of the maze generator (mazebt.simulator.generator); every key can be overridden by a
# keyword of generate_world() or an option of `mazebt world generate`. Lengths in metres.

kind: maze             # maze: a course-like grid maze; corridor: a corridor-challenge world

maze:
  rows: 6              # grid cells along y
  cols: 6              # grid cells along x
  min_width: 0.5       # corridor widths (per grid row and per column) drawn in [min, max]
  max_width: 1.5
  loops: 2             # extra openings after the spanning tree, each closing a loop
  door: true           # one door at a dead end (end wall = the door, 0.5..1.5 m)
  door_required: true  # the door lies on the only way to the exit (no loop bypasses it)
  open_space: true     # one block of cells with its interior walls removed
  open_space_rows: 3   # size of that block (cells)
  open_space_cols: 2
  middle_wall: true    # leave a free-standing wall in the middle of the open space
  rotation_deg: 0.0    # rotate the whole maze by this angle about its start corner [deg]
  exit_depth: 1.0      # depth of the exit polygon outside the boundary opening

corridor:
  min_width: 0.5       # corridor width drawn in [min, max]
  max_width: 1.5
  min_exit_distance: 1.0   # start to the near side of the side exit, drawn in [min, max]
  max_exit_distance: 10.0
  side_width_min: 0.5  # side corridor width drawn in [min, max]
  side_width_max: 1.5
  max_skew_deg: 1.5    # each corridor wall is tilted by up to this angle (walls roughly parallel)
  beyond_exit: 2.0     # the main corridor goes on this far past the side exit, then is open
  side_length: 3.0     # length of the side corridor
  exit_depth: 1.0      # depth of the exit region at the end of the side corridor
  behind_start: 0.6    # closed back wall this far behind the start
