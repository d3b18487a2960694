# Corridor challenge (course rules): a wide straight corridor (1.4 m), the side exit to the
# left 8 m from the start (1.2 m wide), far end open. Take the first exit.
name: corridor_left_wide
robot: {start: [0.0, 0.0, 0.0]}
walls:
  - {id: back, segment: [[-0.6, -0.7], [-0.6, 0.7]]}        # closed back end
  - {id: right, segment: [[-0.6, -0.7], [11.2, -0.7]]}   # right wall, full length, open at the far end
  - {id: left_near, segment: [[-0.6, 0.7], [8.0, 0.7]]}   # left wall up to the side exit
  - {id: left_far, segment: [[9.2, 0.7], [11.2, 0.7]]}   # left wall after the side exit
  - {id: exit_near, segment: [[8.0, 0.7], [8.0, 3.7]]}   # side corridor, near wall
  - {id: exit_far, segment: [[9.2, 0.7], [9.2, 3.7]]}   # side corridor, far wall
exit: [[7.9, 2.7], [9.3, 2.7], [9.3, 4.2], [7.9, 4.2]]
