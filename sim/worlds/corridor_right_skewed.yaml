# Corridor challenge (course rules): walls slightly non-parallel (left wall tilted by 0.86 deg,
# right by 0.29 deg: 1.0 m wide at the start, 1.09 m at the far end), the side exit to the
# right 6.5 m from the start (0.9 m wide), far end open. Take the first exit.
name: corridor_right_skewed
robot: {start: [0.0, 0.0, 0.0]}
walls:
  - {id: back, segment: [[-0.6, -0.503], [-0.6, 0.491]]}        # closed back end
  - {id: left, segment: [[-0.6, 0.491], [9.4, 0.641]]}   # left wall, full length, open at the far end
  - {id: right_near, segment: [[-0.6, -0.503], [6.5, -0.4675]]}   # right wall up to the side exit
  - {id: right_far, segment: [[7.4, -0.463], [9.4, -0.453]]}   # right wall after the side exit
  - {id: exit_near, segment: [[6.5, -0.4675], [6.5, -3.4675]]}   # side corridor, near wall
  - {id: exit_far, segment: [[7.4, -0.463], [7.4, -3.4675]]}   # side corridor, far wall
exit: [[6.4, -3.9675], [7.5, -3.9675], [7.5, -2.4675], [6.4, -2.4675]]
