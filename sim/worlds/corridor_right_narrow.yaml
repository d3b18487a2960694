# Corridor challenge (course rules): a narrow straight corridor (0.6 m), the side exit to the
# right 2.5 m from the start (0.6 m wide), far end open. Take the first exit.
name: corridor_right_narrow
robot: {start: [0.0, 0.0, 0.0]}
walls:
  - {id: back, segment: [[-0.6, -0.3], [-0.6, 0.3]]}        # closed back end
  - {id: left, segment: [[-0.6, 0.3], [5.1, 0.3]]}   # left wall, full length, open at the far end
  - {id: right_near, segment: [[-0.6, -0.3], [2.5, -0.3]]}   # right wall up to the side exit
  - {id: right_far, segment: [[3.1, -0.3], [5.1, -0.3]]}   # right wall after the side exit
  - {id: exit_near, segment: [[2.5, -0.3], [2.5, -3.3]]}   # side corridor, near wall
  - {id: exit_far, segment: [[3.1, -0.3], [3.1, -3.3]]}   # side corridor, far wall
exit: [[2.4, -3.8], [3.2, -3.8], [3.2, -2.3], [2.4, -2.3]]
