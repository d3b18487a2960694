# Defaults of the maze solvers (mazebt.solving). A tree's YAML names a solver and may override
# any of its options; unknown names and keys are reported with a "did you mean".

default: explorer           # the solver used when a tree does not name one

right_hand:                 # the seed team's fallback: right-hand rule with loop detection
  skip_dead_ends: false     # true: never enter an opening the laser saw to be a dead end
  take_seen_exit: true      # take an opening at this node through which the exit is visible

tremaux:                    # Trémaux's marks on passage ends: each passage at most twice
  skip_dead_ends: false
  take_seen_exit: true

explorer:                   # the time-minimising default
  # A turn costs time: about 1.3 s for a quarter turn at 1.2 rad/s with braking and starting
  # again, which at the cruise speed of ~0.4 m/s is worth about half a metre of driving.
  turn_90_m: 0.5            # cost of a quarter turn as equivalent driving distance [m]
  turn_180_m: 0.9           # cost of turning round [m]
  door_cost_m: 20.0         # a door candidate competes with unexplored ways at this extra cost [m]
  outward_bias: 1.0         # metres of route one metre farther from the start is worth
