# Corridor challenge (course rules): 0.8 m corridor, the side exit to the left 10 m from the
# start (0.7 m wide; the longest distance the rules allow), far end open 3 m further.
name: corridor_left_far
robot: {start: [0.0, 0.0, 0.0]}
walls:
  - {id: back, segment: [[-0.6, -0.4], [-0.6, 0.4]]}        # closed back end
  - {id: right, segment: [[-0.6, -0.4], [13.0, -0.4]]}   # right wall, full length, open at the far end
  - {id: left_near, segment: [[-0.6, 0.4], [10.0, 0.4]]}   # left wall up to the side exit
  - {id: left_far, segment: [[10.7, 0.4], [13.0, 0.4]]}   # left wall after the side exit
  - {id: exit_near, segment: [[10.0, 0.4], [10.0, 3.4]]}   # side corridor, near wall
  - {id: exit_far, segment: [[10.7, 0.4], [10.7, 3.4]]}   # side corridor, far wall
exit: [[9.9, 2.4], [10.8, 2.4], [10.8, 3.9], [9.9, 3.9]]
