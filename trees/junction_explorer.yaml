# The junction-graph explorer: corridor following, decisions at junctions with the graph-level
# explorer solver (mazebt.solving.explorer). Kept beside the frontier default (trees/maze.yaml)
# because the measurements compare them; wall_follower.yaml and tremaux.yaml share its structure.
description: >
  Maze solving. The task and the safety guard run side by side. The task, by priority: leave
  once outside the maze; at a new decision point record it in the junction graph, let the solver
  decide and carry the decision out (turn round, try a door, or turn into an opening); else
  follow the corridor, and when it is blocked mark it and turn back. Once the laser sees out
  of the maze through a gap, the robot heads straight for it; when the solver finds no way
  out, the robot stops and the run ends as no_exit.
tree:
  parallel: {name: Pico, policy: success_on_one}
  children:
    - subtree: maze_task
    - leaf: safety_guard
      name: Safety
subtrees:
  maze_task:
    selector: {name: SolveMaze, memory: false}
    children:
      - sequence: {name: LeaveMaze, memory: false}
        children:
          - leaf: exit_seen
            name: Outside
          - leaf: leave_exit
            name: DriveOut
      - sequence: {name: GoForTheWayOut, memory: false}
        children:
          - leaf: way_out_seen
            name: WayOutSeen
            params: {max_distance: 4.0}
          - leaf: head_for_way_out
            name: HeadForIt
      - subtree: decide_at_junction
      - sequence: {name: NoWayOut, memory: true}
        children:
          - leaf: decision_is
            name: SolverGaveUp
            params: {action: no_way_out}
          - leaf: stop
            name: StopForGood
          - leaf: end_run
            name: NoExit
            params: {reason: no_exit}
      - subtree: drive_on

  decide_at_junction:
    sequence: {name: AtDecisionPoint, memory: true}
    children:
      - leaf: new_decision_point
        name: NewDecisionPoint
      - leaf: record_junction
        name: RecordInGraph
      - leaf: decide
        name: Solve
        params: {solver: explorer}
      - selector: {name: CarryOut, memory: true}
        children:
          - sequence: {name: TurnBack, memory: true}
            children:
              - leaf: decision_is
                name: IsTurnAround
                params: {action: turn_around}
              - leaf: turn_around
                name: TurnAround
          - subtree: try_door
          - leaf: take_turn
            name: Turn

  try_door:
    sequence: {name: TryDoor, memory: true}
    children:
      - leaf: decision_is
        name: IsDoor
        params: {action: door}
      - selector: {name: OpenOrGiveUp, memory: true}
        children:
          - sequence: {name: OpenDoor, memory: true}
            children:
              - leaf: approach_wall
                name: Approach
                params: {distance: 0.35}
              - leaf: stop
                name: StandStill
              - leaf: request_door
                name: Ring
              - leaf: wait_door_open
                name: WaitOpen
                params: {timeout: 8.0}
          - sequence: {name: NoDoor, memory: true}
            children:
              - leaf: mark_opening
                name: MarkDeadEnd
                params: {state: dead_end}
              - leaf: turn_around
                name: TurnAwayFromWall

  drive_on:
    selector: {name: DriveOn, memory: false}
    children:
      - leaf: follow_corridor
        name: FollowCorridor
      - sequence: {name: Blocked, memory: true}
        children:
          - leaf: mark_opening
            name: MarkBlocked
            params: {state: blocked, forget_node: true}
          - leaf: turn_around
            name: TurnBackFromBlock
