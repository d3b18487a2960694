# Idiom: `include:` makes another file's subtrees available (path relative to this file).
description: >
  Include. The subtrees `raise_flag` and `wait_for_flag` come from library.yaml. A parallel
  raises the flag after three ticks while the other branch waits for it.
include: [library.yaml]
tree:
  parallel: {name: RaiseAndWait, policy: success_on_all, synchronise: true}
  children:
    - sequence: {name: RaiseLater, memory: true}
      children:
        - leaf: wait_ticks
          params: {ticks: 3}
        - subtree: raise_flag
    - subtree: wait_for_flag
