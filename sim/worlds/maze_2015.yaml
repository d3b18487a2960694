# Reconstruction of the final maze of the TU/e Embedded Motion Control maze challenge 2015, after
# the seed document ("Final maze challenge"): "a relatively standard part containing a loop, with
# a branch that led to a door. Behind this door was a short corridor followed by an open space
# with a wall in the middle. At the other end of the open space the exit was situated."
#
# Layout (metres), 1 m corridors, walls axis-aligned:
#   x 0..5   the standard part on a 1 m grid: start bottom left facing a long corridor east that
#            ends in a dead end. Its right (south) wall steps out by 0.35 m halfway: the
#            "junction with the parallel wall offset" where the seed team's robot saw a way to
#            the right that was not there. North of it a ring corridor around a pillar
#            (x 2..3, y 2..3) entered from the west column and from the north corridor (so two
#            loops), a hook ending in a dead end in the north-east, and a branch east from the
#            ring to the door's dead end.
#   x = 5    the door (y 2..3) is the end wall of that dead end (1.0 m; side walls 1.0 m long).
#   x 5..6.5 the short corridor behind the door.
#   x 6.5..10, y 0..5  the open space, a free-standing wall in its middle (x = 8.25, y 1..4).
#   x = 10   the exit opening (y 2..3) behind the middle wall; the exit region lies outside.
name: maze_2015
robot: {start: [0.5, 0.5, 0.0]}
walls:
  # standard part: outer walls (the east one leaves the door gap at y 2..3). The south wall
  # steps out by 0.35 m at x = 2.5: the offset junction of the seed document (no way out there)
  - {id: offset_a, segment: [[0.0, 0.0], [2.5, 0.0]]}
  - {id: offset_step, segment: [[2.5, 0.0], [2.5, -0.35]]}
  - {id: offset_b, segment: [[2.5, -0.35], [5.0, -0.35]]}
  - [[0.0, 5.0], [5.0, 5.0]]
  - [[0.0, 0.0], [0.0, 5.0]]
  - [[5.0, -0.35], [5.0, 2.0]]
  - [[5.0, 3.0], [5.0, 5.0]]
  # standard part: interior walls
  - [[1.0, 1.0], [4.0, 1.0]]     # separates the bottom corridor (a dead end trap) from the ring
  - [[1.0, 4.0], [3.0, 4.0]]
  - [[1.0, 1.0], [1.0, 2.0]]
  - [[1.0, 3.0], [1.0, 4.0]]
  - [[4.0, 1.0], [4.0, 2.0]]
  - [[4.0, 3.0], [4.0, 4.0]]
  - {id: pillar_s, segment: [[2.0, 2.0], [3.0, 2.0]]}   # the pillar inside the loop
  - {id: pillar_n, segment: [[2.0, 3.0], [3.0, 3.0]]}
  - {id: pillar_w, segment: [[2.0, 2.0], [2.0, 3.0]]}
  - {id: pillar_e, segment: [[3.0, 2.0], [3.0, 3.0]]}
  # the door's dead end (x 4..5, y 2..3): side walls
  - {id: dead_end_s, segment: [[4.0, 2.0], [5.0, 2.0]]}
  - {id: dead_end_n, segment: [[4.0, 3.0], [5.0, 3.0]]}
  # short corridor behind the door
  - [[5.0, 2.0], [6.5, 2.0]]
  - [[5.0, 3.0], [6.5, 3.0]]
  # open space
  - [[6.5, 0.0], [6.5, 2.0]]
  - [[6.5, 3.0], [6.5, 5.0]]
  - [[6.5, 0.0], [10.0, 0.0]]
  - [[6.5, 5.0], [10.0, 5.0]]
  - [[10.0, 0.0], [10.0, 2.0]]
  - [[10.0, 3.0], [10.0, 5.0]]
  - {id: middle_wall, segment: [[8.25, 1.0], [8.25, 4.0]]}
doors:
  - {id: door1, segment: [[5.0, 2.0], [5.0, 3.0]]}
exit: [[10.0, 2.0], [11.0, 2.0], [11.0, 3.0], [10.0, 3.0]]
