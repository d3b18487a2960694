# A library file: subtrees only, no `tree:`. Other files pull it in with `include:`.
description: Shared subtrees for the include example.
subtrees:
  wait_for_flag:
    # RUNNING until the key `flag` is true: the condition is re-checked every tick.
    selector: {name: WaitForFlag, memory: false}
    children:
      - leaf: blackboard_equals
        name: FlagSet
        params: {equals: true}
        remap: {value: flag}
      - leaf: running
        name: Waiting
  raise_flag:
    leaf: set_blackboard
    name: RaiseFlag
    params: {value: true}
    remap: {value: flag}
