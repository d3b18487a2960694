# Idiom: py_trees decorators by name, with their arguments under `args:` and one `child:`.
description: >
  Decorators. A failing attempt is retried, a wait that takes too long is cut by a timeout
  (seconds of the tree's clock), an inverter turns "not there yet" into success, and
  status_to_blackboard records a child's result for other leaves to read.
tree:
  sequence: {name: Main, memory: true}
  children:
    - decorator: retry
      name: TryTwice
      args: {num_failures: 2}
      child:
        decorator: one_shot
        args: {policy: on_completion}
        child: {leaf: succeed}
    - decorator: inverter
      name: NotWrittenYet
      child:
        leaf: blackboard_exists
        remap: {value: report}
    - decorator: status_to_blackboard
      name: Record
      args: {key: report}
      child:
        decorator: timeout
        args: {duration: 1000.0}
        child:
          leaf: wait_ticks
          params: {ticks: 2}
    - decorator: failure_is_success
      name: Optional
      child: {leaf: fail}
