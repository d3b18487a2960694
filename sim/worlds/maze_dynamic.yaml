# Dynamic events (7 x 3 grid of 1 m cells). Two ways lead from the start to the exit in the east:
# the bottom corridor (about 6.5 m) and a detour over the top corridor (about 8.5 m).
# Event 0: when the robot enters the bottom corridor at x 2..3, a wall ('block') appears across
# it at x = 5, so the robot must notice the change, turn and take the detour.
# Event 1: at t = 5 s a wall ('pocket_gate') closes the dead-end pocket off the top corridor
# (x 3..4, y 1..2). The oracle plans in the world after both events.
name: maze_dynamic
robot: {start: [0.5, 0.5, 0.0]}
walls:
  - [[0.0, 0.0], [7.0, 0.0]]
  - [[1.0, 1.0], [6.0, 1.0]]
  - [[1.0, 2.0], [3.0, 2.0]]
  - [[4.0, 2.0], [6.0, 2.0]]
  - [[0.0, 3.0], [7.0, 3.0]]
  - [[0.0, 0.0], [0.0, 3.0]]
  - [[1.0, 1.0], [1.0, 2.0]]
  - [[3.0, 1.0], [3.0, 2.0]]
  - [[4.0, 1.0], [4.0, 2.0]]
  - [[6.0, 1.0], [6.0, 2.0]]
  - [[7.0, 1.0], [7.0, 3.0]]
exit: [[7.0, 0.0], [8.0, 0.0], [8.0, 1.0], [7.0, 1.0]]
events:
  - when_robot_in: [[2.0, 0.0], [3.0, 0.0], [3.0, 1.0], [2.0, 1.0]]
    add_walls: [{id: block, segment: [[5.0, 0.0], [5.0, 1.0]]}]
  - at: 5.0
    add_walls: [{id: pocket_gate, segment: [[3.0, 2.0], [4.0, 2.0]]}]
