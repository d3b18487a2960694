# A door as a shortcut (7 x 4 grid of 1 m cells): the bottom corridor from the start ends after
# 3 m in a dead end whose end wall (x = 3, 1 m) is door1; behind it the corridor runs on to the
# exit. The detour over the top corridor needs no door but is about 3.7 m longer. At 0.5 m/s the
# door (stop, request, 1 m / 0.3 m/s opening: about 3.4 s) is faster, so the oracle takes it.
name: maze_door_shortcut
robot: {start: [0.5, 0.5, 0.0]}
walls:
  - [[0.0, 0.0], [7.0, 0.0]]
  - [[1.0, 1.0], [6.0, 1.0]]
  - [[1.0, 3.0], [6.0, 3.0]]
  - [[0.0, 4.0], [7.0, 4.0]]
  - [[0.0, 0.0], [0.0, 4.0]]
  - [[1.0, 1.0], [1.0, 3.0]]
  - [[6.0, 1.0], [6.0, 3.0]]
  - [[7.0, 1.0], [7.0, 4.0]]
doors:
  - {id: door1, segment: [[3.0, 0.0], [3.0, 1.0]]}
exit: [[7.0, 0.0], [8.0, 0.0], [8.0, 1.0], [7.0, 1.0]]
