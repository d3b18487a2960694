# Corridor challenge (course rules, 2016 text as stand-in): a straight corridor, one exit to the
# left 4 m from the start, far end open. Take the first exit.
name: corridor_left
robot: {start: [0.0, 0.0, 0.0]}
walls:
  - [[-1.0, -0.5], [6.0, -0.5]]      # right wall, full length
  - [[-1.0, 0.5], [4.0, 0.5]]        # left wall up to the side exit
  - [[4.8, 0.5], [6.0, 0.5]]         # left wall after the side exit
  - [[-1.0, -0.5], [-1.0, 0.5]]      # closed back end
  - [[4.0, 0.5], [4.0, 4.0]]         # side corridor, near wall
  - [[4.8, 0.5], [4.8, 4.0]]         # side corridor, far wall
exit: [[3.9, 3.0], [4.9, 3.0], [4.9, 4.5], [3.9, 4.5]]
