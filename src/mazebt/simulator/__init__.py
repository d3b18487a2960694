"""The simulator: one implementation of the robot abstraction, with worlds and ground truth.

Robot software never imports this package; only the command line and the run harness do.

Five lines to drive it::

    from mazebt.simulator import make
    sim = make("corridor_left")               # a shipped world by name, or a path
    sim.command(BaseReference(vx=0.5))
    sim.run_for(3.0)
    print(sim.outcome, sim.pose)
"""

from mazebt.simulator.config import SimConfig, load_sim_config
from mazebt.simulator.simulator import OUTCOMES, SimRobot, Simulator
from mazebt.simulator.world import World, load_world
from mazebt.simulator.worlds import make, resolve_world, shipped_worlds

__all__ = ["OUTCOMES", "SimConfig", "SimRobot", "Simulator", "World", "load_sim_config",
           "load_world", "make", "resolve_world", "shipped_worlds"]
