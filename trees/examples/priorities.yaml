# Idiom: a selector without memory is a priority list; it re-checks higher-priority branches every
# tick and preempts (stops) a lower one that was running when a higher one becomes possible.
description: >
  Priorities. Work counts ticks forever, until an alarm is raised (by the Clock branch, after three
  ticks). The OnAlarm branch starts with a condition, so it is skipped while there is no alarm; as
  soon as there is one, it takes over and Work is stopped. The parallel ends when a branch succeeds.
tree:
  parallel: {name: World, policy: success_on_one}
  children:
    - sequence: {name: Clock, memory: true}
      children:
        - leaf: wait_ticks
          params: {ticks: 3}
        - leaf: set_blackboard
          name: RaiseAlarm
          remap: {value: alarm}
        - leaf: running
          name: Idle
    - selector: {name: Priorities, memory: false}
      children:
        - sequence: {name: OnAlarm, memory: false}
          children:
            - leaf: blackboard_equals
              name: Alarm
              remap: {value: alarm}
            - leaf: count_ticks
              name: Handle
              params: {until: 2}
              remap: {counter: alarm_ticks}
        - leaf: count_ticks
          name: Work
          remap: {counter: work_ticks}
