# The default tree: find the exit of an unknown maze (Task-Skill-Motion, after the 2015 design)
# with the time-minimising frontier solver on the occupancy grid. The junction-graph trees
# (junction_explorer.yaml, wall_follower.yaml, tremaux.yaml) are the baselines it is measured
# against.
description: >
  Maze solving. The task and the safety guard run side by side. The task, by priority: leave
  once outside the maze; head for a gap the laser sees out of the maze through; else explore:
  drive to the cheapest frontier of what the laser has seen (dead ends it has seen to the end
  leave none), or to a door candidate when that is cheaper, and there stand still, ask, wait
  and note whether it opened. When nothing is left to explore the robot stops and the run ends
  as no_exit. Beside the task, passing within reach of a door candidate with its end wall in
  view, the robot asks for it once in passing (one tick of zero command): the world model sees
  a door slide open and marks it opened without a stop and a wait.
tree:
  parallel: {name: Pico, policy: success_on_one}
  children:
    - subtree: maze_task
    # After the task (it replaces the task's command by a stop for the tick it asks), before
    # the guard.
    - leaf: ask_in_passing
      name: AskInPassing
    - leaf: safety_guard
      name: Safety
      # Turning on the spot to face a path behind sweeps the rear corners through the blind
      # cone: remember what was seen there for longer than the default.
      # And a turn may only swing the footprint through space the laser has covered.
      params: {memory_m: 2.0, covered_turns: true}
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
      # With memory: once the gap is seen the skill runs on (through the mouth, where the gap is
      # no longer framed) until it fails itself. It meets the gap square to the outline: driven
      # at from the side, the exit area was crossed at a corner and the robot wandered outside.
      - sequence: {name: GoForTheWayOut, memory: true}
        children:
          - leaf: way_out_seen
            name: WayOutSeen
            params: {max_distance: 4.0}
          - leaf: head_out_square
            name: HeadOutSquare
      - sequence: {name: ExploreAndTryDoors, memory: true}
        children:
          - leaf: explore
            name: Explore
          - subtree: try_door
      - sequence: {name: NoWayOut, memory: true}
        children:
          - leaf: stop
            name: StopForGood
          - leaf: end_run
            name: NoExit
            params: {reason: no_exit}

  try_door:
    selector: {name: OpenOrGiveUp, memory: true}
    children:
      - sequence: {name: OpenDoor, memory: true}
        children:
          - leaf: stop
            name: StandStill
          - leaf: request_door
            name: Ring
          - leaf: wait_door_open
            name: WaitOpen
            # A door starts sliding at once (0.3 m/s) and the scan shows it within a few ticks
            # (slid_beams), wherever it is: 3 s is ample.
            params: {timeout: 3.0}
          - leaf: door_tried
            name: NoteOpened
            params: {opened: true}
      - leaf: door_tried
        name: NoteNoDoor
        params: {opened: false}
