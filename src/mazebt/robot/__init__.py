"""Robot abstraction: the only door between robot software and the world.

Robot software (vision, world model, skills, the tree, the supervisor) talks to a robot only
through :class:`~mazebt.robot.protocol.Robot` and the messages in :mod:`mazebt.robot.messages`.
The simulator is one implementation; a real-robot adapter is another.
"""

from mazebt.robot.config import RobotConfig, load_robot_config
from mazebt.robot.messages import BaseReference, LaserScan, Odometry
from mazebt.robot.protocol import Robot

__all__ = ["BaseReference", "LaserScan", "Odometry", "Robot", "RobotConfig", "load_robot_config"]
