# The exit lies off a loop: a ring corridor around an island of walls that touches nothing
# else (5 x 5 grid of 1 m cells, the island is the inner 3 x 3 block with a dead-end pocket
# from the south). The robot starts in the north of the ring facing east with the island on its
# right, so a right-hand wall follower circles the island forever; the exit is an opening in
# the west outer wall at y 1..2.
name: maze_island
robot: {start: [2.5, 4.5, 0.0]}
walls:
  - [[0.0, 0.0], [5.0, 0.0]]
  - [[1.0, 1.0], [2.0, 1.0]]
  - [[3.0, 1.0], [4.0, 1.0]]
  - [[2.0, 2.0], [3.0, 2.0]]
  - [[1.0, 4.0], [4.0, 4.0]]
  - [[0.0, 5.0], [5.0, 5.0]]
  - [[0.0, 0.0], [0.0, 1.0]]
  - [[0.0, 2.0], [0.0, 5.0]]
  - [[1.0, 1.0], [1.0, 4.0]]
  - [[2.0, 1.0], [2.0, 2.0]]
  - [[3.0, 1.0], [3.0, 2.0]]
  - [[4.0, 1.0], [4.0, 4.0]]
  - [[5.0, 0.0], [5.0, 5.0]]
exit: [[-1.0, 1.0], [0.0, 1.0], [0.0, 2.0], [-1.0, 2.0]]
