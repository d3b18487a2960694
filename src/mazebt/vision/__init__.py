"""Laser vision: one scan in, one immutable :class:`Perception` out (``perceive(scan, config)``).

Robot software: this package never imports the simulator or reads ground truth.
"""

from mazebt.vision.config import VisionConfig, load_vision_config
from mazebt.vision.perception import (
    Corner,
    Junction,
    JunctionKind,
    Opening,
    Perception,
    Quality,
    WallLine,
)
from mazebt.vision.pipeline import Vision, perceive, perceive_detailed

__all__ = ["Corner", "Junction", "JunctionKind", "Opening", "Perception", "Quality",
           "Vision", "VisionConfig", "WallLine", "load_vision_config", "perceive", "perceive_detailed"]
