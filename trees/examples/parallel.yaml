# Idiom: a parallel ticks all its children every tick; its policy decides when it is done.
description: >
  Parallel. A worker and a watchdog run side by side. With success_on_selected the parallel
  succeeds as soon as the children listed in `selected` have succeeded, whatever the others
  (here the never-ending watchdog) are doing; they are then stopped.
tree:
  parallel: {name: WorkWithWatchdog, policy: success_on_selected, selected: [Worker], synchronise: true}
  children:
    - leaf: wait_ticks
      name: Worker
      params: {ticks: 3}
    - leaf: count_ticks
      name: Watchdog
      remap: {counter: watchdog_ticks}
