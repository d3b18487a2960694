# Known-map oracle settings (see mazebt.simulator.oracle). All lengths in metres.

margin_m: 0.001        # added to the inflation radius min(footprint)/2, so paths never graze walls
quad_segs: 2           # polygon vertices per quarter circle of the inflated caps (inscribed)
goal_headings: 8       # headings in [0, pi) tried when fitting the footprint into the exit
door_request_s: 0.1    # one control tick to send the open-door request after stopping [s]
max_door_subsets: 16   # try every combination of opened doors while 2^doors is at most this
events: final          # final: plan in the world after every event; initial: ignore events
