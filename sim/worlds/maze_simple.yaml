# A simply connected maze (a spanning tree of a 5 x 4 grid of 1 m cells: no loops), so a wall
# follower is guaranteed to get out. Dead ends at (1.5, 2.5) and (4.5, 0.5); exit in the east
# wall of the top-right cell.
name: maze_simple
robot: {start: [0.5, 0.5, 0.0]}
walls:
  - [[0.0, 0.0], [5.0, 0.0]]
  - [[0.0, 1.0], [2.0, 1.0]]
  - [[4.0, 1.0], [5.0, 1.0]]
  - [[1.0, 2.0], [4.0, 2.0]]
  - [[3.0, 3.0], [5.0, 3.0]]
  - [[0.0, 4.0], [5.0, 4.0]]
  - [[0.0, 0.0], [0.0, 4.0]]
  - [[1.0, 2.0], [1.0, 3.0]]
  - [[2.0, 2.0], [2.0, 4.0]]
  - [[3.0, 0.0], [3.0, 1.0]]
  - [[5.0, 0.0], [5.0, 3.0]]
exit: [[5.0, 3.0], [6.0, 3.0], [6.0, 4.0], [5.0, 4.0]]
