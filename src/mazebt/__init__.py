"""mazebt: behaviour-tree autonomy for a holonomic Pico-like robot in unknown, changing mazes.

Layers (after the Task-Skill-Motion model of the 2015 EMC group 4 design):

- ``mazebt.robot``      robot abstraction: messages, the Robot protocol, limits and gains.
- ``mazebt.simulator``  one implementation of the robot abstraction, with worlds and ground truth.
- robot software, which only sees ``mazebt.robot``: ``vision``, ``world_model``, ``motion``,
  ``solving``, ``bt`` and ``supervisor``.
- ``mazebt.cli`` and ``mazebt.harness`` wire the two sides together and score runs.
"""

__version__ = "0.1.0"
