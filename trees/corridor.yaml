# The corridor challenge (course rules): follow the corridor, take the first side exit, leave.
description: >
  Corridor challenge. The task and the safety guard run side by side; the guard scales whatever
  the task commands so the footprint never touches a wall. The task is a priority selector: leave
  when outside the maze, else take the first side opening (committed once begun: memory), else
  follow the corridor.
tree:
  parallel: {name: Pico, policy: success_on_one}
  children:
    - subtree: corridor_task
    - leaf: safety_guard
      name: Safety
      # Points also age with time (2 s standing still): in a 0.5 m mouth, remembered points a
      # little off by odometry otherwise hold the body for good (gen_corridor_9).
      params: {memory_m: 1.0, memory_s: 2.0}
subtrees:
  corridor_task:
    selector: {name: CorridorChallenge, memory: false}
    children:
      - sequence: {name: LeaveMaze, memory: false}
        children:
          - leaf: exit_seen
            name: Outside
          - leaf: leave_exit
            name: DriveOut
      - sequence: {name: TakeFirstExit, memory: true}
        children:
          - leaf: opening_seen
            name: SideOpening
            params: {opening: side, max_distance: 1.0}
          - leaf: choose_opening
            name: FirstSide
            params: {preference: [left, right]}
          - leaf: take_turn
            name: Turn
          - leaf: follow_corridor
            name: FollowSideCorridor
      - leaf: follow_corridor
        name: FollowCorridor
