# Idiom: define a piece of behaviour once under `subtrees:` and use it several times.
description: >
  Subtree reuse. `announce` is written once and used twice; each use gets its own node name
  (siblings must have distinct names) and its own remap, so the two uses write different keys.
tree:
  sequence: {name: Main, memory: true}
  children:
    - subtree: announce
      name: AnnounceStart
      remap: {value: started}
    - leaf: wait_ticks
      name: Work
      params: {ticks: 2}
    - subtree: announce
      name: AnnounceDone
      remap: {value: done}
subtrees:
  announce:
    sequence: {memory: true}
    children:
      - leaf: wait_ticks
        params: {ticks: 1}
      - leaf: set_blackboard
        params: {value: true}
