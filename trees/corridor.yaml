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
