# Idiom: a leaf reads and writes keys by their declared names (see docs/leaves.md); `remap`
# points those names at real blackboard keys, per node or for a whole branch.
description: >
  Remapping. count_ticks declares the key `counter`; here one node counts into `laps` and another
  into `steps`. The remap on the `Check` sequence applies to every leaf below it: its
  blackboard_equals reads `value`, remapped first by the leaf (value -> counter) and then by the
  sequence (counter -> laps).
tree:
  sequence: {name: Main, memory: true}
  children:
    - leaf: count_ticks
      name: CountLaps
      params: {until: 2}
      remap: {counter: laps}
    - leaf: count_ticks
      name: CountSteps
      params: {until: 3}
      remap: {counter: steps}
    - sequence: {name: Check, memory: false}
      remap: {counter: laps}
      children:
        - leaf: blackboard_equals
          name: TwoLaps
          params: {equals: 2}
          remap: {value: counter}
