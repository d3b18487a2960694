"""The robot protocol: what any robot (simulated or real) offers robot software."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from mazebt.robot.messages import BaseReference, LaserScan, Odometry


@runtime_checkable
class Robot(Protocol):
    """A Pico-like robot as robot software sees it, after the course's ``emc::IO``.

    The base keeps applying the last reference until a new one arrives. Reads return the newest
    message, or ``None`` when none has arrived yet. ``wait`` blocks (or, in simulation, advances
    simulated time) until the next control period; it is how a supervisor keeps its rate.
    """

    def ok(self) -> bool:
        """False once the robot (or the attempt) has ended."""
        ...

    def read_laser(self) -> LaserScan | None:
        """Newest laser scan."""
        ...

    def read_odometry(self) -> Odometry | None:
        """Newest odometry."""
        ...

    def send_base_reference(self, reference: BaseReference) -> None:
        """Command the base; clipped to the robot's limits by the robot itself."""
        ...

    def send_open_door_request(self) -> None:
        """Ask for the door in front of the robot to be opened (the course's door bell)."""
        ...

    def wait(self, period: float) -> None:
        """Let ``period`` seconds pass (real or simulated)."""
        ...

    def now(self) -> float:
        """Current time on the robot's clock [s]."""
        ...
