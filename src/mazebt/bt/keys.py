"""The blackboard keys maze leaves share, declared once so their meaning is written in one place.

Leaves list the ones they read and write in ``READS`` / ``WRITES``; the supervisor declares the
ones it writes each tick (``perception``, ``odometry``, ``scan``, ``time``, the configurations) and
the ones it reads after the tick (``command_safe``, ``door_request``).
"""

from mazebt.bt.leaf import Key

PERCEPTION = Key("perception", "what laser vision made of this tick's scan", "Perception")
ODOMETRY = Key("odometry", "this tick's odometry", "Odometry")
SCAN = Key("scan", "this tick's laser scan", "LaserScan")
TIME = Key("time", "the robot's clock at this tick [s]", "float")
ROBOT_CONFIG = Key("robot_config", "limits, footprint and gains of the robot", "RobotConfig")
MOTION_CONFIG = Key("motion_config", "motion-skill parameters", "MotionConfig")
COMMAND = Key("command", "base reference a motion skill asks for", "BaseReference")
COMMAND_SAFE = Key("command_safe", "the reference after the safety guard: what is sent", "BaseReference")
GUARD_POINTS = Key("guard_points", "the points the safety guard checked last tick (scan plus "
                   "remembered blind-cone points), robot frame, (N, 2)", "ndarray")
DOOR_REQUEST = Key("door_request", "True to send an open-door request this tick", "bool")
CHOSEN_OPENING = Key("chosen_opening", "the opening the maze-solving skill chose at this junction", "Opening")
POSE = Key("pose", "the robot's pose (x, y, a) in the compass-aligned map frame", "tuple")
POSE_COVARIANCE = Key("pose_covariance", "3 x 3 covariance of the pose (None without localisation)",
                      "ndarray")
WALL_MAP = Key("wall_map", "the localiser's map of walls (None without localisation)", "WallMap")
OCCUPANCY = Key("occupancy", "the occupancy grid in the map frame (None when the world model "
                "keeps none)", "OccupancyGrid")
WEAK_DOORS = Key("weak_doors", "the graph's door candidates whose side walls were hardly seen "
                 "occupied: tried only when nothing else is left (frozenset of node ids)",
                 "frozenset")
TARGET = Key("target", "where the frontier solver sends the robot (a frontier or a door "
             "candidate), or None", "Target")
ODOMETRY_M = Key("odometry_m", "odometry path length so far [m]", "float")
GRAPH = Key("graph", "the junction graph (semantic world model)", "JunctionGraph")
CURRENT_NODE = Key("current_node", "the graph node the robot last decided at, or None", "str")
DEPARTURE = Key("departure", "(node, world direction, odometry_m) of the last departure", "tuple")
DECISION = Key("decision", "the maze solver's last decision", "Decision")
TASK_DONE = Key("task_done", "set to a reason (e.g. no_exit) to end the attempt; the supervisor "
                "stops", "str")
