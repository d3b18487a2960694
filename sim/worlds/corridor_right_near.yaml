# Corridor challenge (course rules): 1.0 m corridor, the side exit to the right only 1 m from
# the start (0.8 m wide; the shortest distance the rules allow), far end open.
name: corridor_right_near
robot: {start: [0.0, 0.0, 0.0]}
walls:
  - {id: back, segment: [[-0.6, -0.5], [-0.6, 0.5]]}        # closed back end
  - {id: left, segment: [[-0.6, 0.5], [6.0, 0.5]]}   # left wall, full length, open at the far end
  - {id: right_near, segment: [[-0.6, -0.5], [1.0, -0.5]]}   # right wall up to the side exit
  - {id: right_far, segment: [[1.8, -0.5], [6.0, -0.5]]}   # right wall after the side exit
  - {id: exit_near, segment: [[1.0, -0.5], [1.0, -3.5]]}   # side corridor, near wall
  - {id: exit_far, segment: [[1.8, -0.5], [1.8, -3.5]]}   # side corridor, far wall
exit: [[0.9, -4.0], [1.9, -4.0], [1.9, -2.5], [0.9, -2.5]]
