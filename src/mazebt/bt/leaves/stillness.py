"""How long the base has stood still: the progress watchdogs of the path-driving leaves."""

from __future__ import annotations

import math


class Stillness:
    """Time since the pose last moved more than ``dist_m`` or turned more than ``angle_rad``.

    Args:
        dist_m: a move farther than this counts as motion [m].
        angle_rad: a turn larger than this counts as motion [rad].
    """

    def __init__(self, dist_m: float, angle_rad: float) -> None:
        self.dist_m, self.angle_rad = dist_m, angle_rad
        self._since: tuple[float, tuple] | None = None   # (time, pose) of the last motion

    def restart(self, now: float, pose) -> None:
        """Count from ``now`` at ``pose``."""
        self._since = (now, tuple(pose))

    def update(self, now: float, pose) -> float | None:
        """Seconds still at ``now``; None when the pose moved (or on the first call)."""
        last = self._since
        if last is None or math.dist(pose[:2], last[1][:2]) > self.dist_m or \
                abs(math.remainder(pose[2] - last[1][2], math.tau)) > self.angle_rad:
            self.restart(now, pose)
            return None
        return now - last[0]
