# No way out: a 4 x 3 grid of 1 m cells whose outer wall is closed all round; the exit region
# lies outside the east wall. `mazebt world oracle` reports length_m null (exit code 1); a robot
# should end cleanly (timeout or 'no exit'), never crash or hit a wall.
name: maze_no_exit
robot: {start: [0.5, 0.5, 0.0]}
walls:
  - [[0.0, 0.0], [4.0, 0.0]]
  - [[0.0, 1.0], [1.0, 1.0]]
  - [[2.0, 1.0], [3.0, 1.0]]
  - [[1.0, 2.0], [3.0, 2.0]]
  - [[0.0, 3.0], [4.0, 3.0]]
  - [[0.0, 0.0], [0.0, 3.0]]
  - [[1.0, 1.0], [1.0, 2.0]]
  - [[3.0, 1.0], [3.0, 2.0]]
  - [[4.0, 0.0], [4.0, 3.0]]
exit: [[4.0, 1.0], [5.0, 1.0], [5.0, 2.0], [4.0, 2.0]]
