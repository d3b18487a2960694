"""``perceive(scan, config) -> Perception``: all vision steps for one scan, in order.

1. beams and points (dropouts filled), 2. compass e_z, 3. world-aligned minimap,
4. junction analysis (walls, openings, front, dead end, open space, door), 5. centring e_y,
6. exit, 7. wall landmarks, 8. a way out seen (a framed gap of no returns). Steps 3 to 5 (the
record's scene) run when a consumer first reads one of their fields. The supervisor
calls this once per 10 Hz tick, through :class:`Vision`, which hands each scan the last one's
e_z (turned by odometry's heading change) so that the compass fits the walls there.
Degenerate scans (no valid beam, NaN or inf everywhere, too few points) give quality flags and a
conservative record, never an exception.
"""

from __future__ import annotations

import math

import numpy as np

from mazebt.robot.messages import LaserScan, Odometry
from mazebt.vision.centring import centre_error, is_exit
from mazebt.vision.compass import (CompassResult, coarse_angle, compass, fold, refine_angle,
                                   trust_points)
from mazebt.vision.config import VisionConfig, load_vision_config
from mazebt.vision.gaps import way_out
from mazebt.vision.junctions import Analysis, analyse
from mazebt.vision.landmarks import extract, from_fits, hough_fits
from mazebt.vision.minimap import Minimap, build_minimap
from mazebt.vision.perception import Junction, JunctionKind, Perception, Quality
from mazebt.vision.points import Beams, beams_from_scan


def perceive(scan: LaserScan, config: VisionConfig | None = None,
             prior_e_z: float | None = None, prior_exact: bool = False) -> Perception:
    """What laser vision makes of one scan (see :class:`~mazebt.vision.perception.Perception`).

    Steps 3 to 5 (minimap, junction analysis, centring) run when the record's first scene field
    is read (:meth:`Perception.with_scene_deferred`), with the same result as run at once.

    Args:
        scan: the laser scan.
        config: vision settings (the packaged defaults when None).
        prior_e_z: the misalignment of a scan a moment ago, if known: the compass then searches
            only near it (``compass.track_half_deg``), and everywhere if nothing is found there.
        prior_exact: ``prior_e_z`` is this scan's e_z predicted (from odometry): the walls are
            fit at it without a search, and searched for everywhere if none is found there.

    Returns:
        The immutable perception record.
    """
    cfg = config or load_vision_config()
    first = _first_steps(scan, cfg, prior_e_z, prior_exact)
    if isinstance(first, Perception):
        return first
    beams, e_z = first[0], first[1]
    return Perception.with_scene_deferred(lambda: _scene(beams, e_z, cfg)[0],
                                          **_fields(scan, cfg, *first))


class Vision:
    """Laser vision for a control loop: :func:`perceive` with compass tracking.

    Each scan's compass starts from the last scan's e_z (the only state kept, with the heading
    odometry had then). Given odometry (``compass.track_odometry``), that e_z less the heading
    turned since is this scan's e_z to a few hundredths of a degree, and the walls are fit there
    without a search; without, the search covers only ``compass.track_half_deg`` around it.
    Every ``compass.track_full_every``-th scan searches all angles, so a wrong lock cannot last.

    Args:
        config: vision settings (the packaged defaults when None).
    """

    def __init__(self, config: VisionConfig | None = None) -> None:
        self.config = config or load_vision_config()
        self._prior: float | None = None
        self._heading: float | None = None
        self._count = 0

    def __call__(self, scan: LaserScan, odometry: Odometry | None = None) -> Perception:
        """The perception of ``scan``; ``odometry`` read with it, when there is one."""
        cc = self.config.compass
        full = self._count % cc.track_full_every == 0
        self._count += 1
        prior, exact = None if full else self._prior, False
        heading = odometry.a if odometry is not None else None
        if prior is not None and cc.track_odometry and heading is not None and \
                self._heading is not None:
            # Turned left by d, the robot must turn d further right to align: e_z falls by d.
            prior, exact = prior - math.remainder(heading - self._heading, math.tau), True
        p = perceive(scan, self.config, prior, exact)
        self._prior, self._heading = p.misalignment_rad, heading
        return p


def perceive_detailed(scan: LaserScan, config: VisionConfig | None = None,
                      prior_e_z: float | None = None
                      ) -> tuple[Perception, Minimap | None, Analysis | None]:
    """:func:`perceive` run whole at once, plus its intermediate minimap and junction analysis
    (for plots)."""
    cfg = config or load_vision_config()
    first = _first_steps(scan, cfg, prior_e_z, False)
    if isinstance(first, Perception):
        return first, None, None
    scene, mm, an = _scene(first[0], first[1], cfg)
    return Perception(**_fields(scan, cfg, *first), **scene), mm, an


def _fields(scan: LaserScan, cfg: VisionConfig, beams: Beams, e_z: float | None,
            flags: frozenset[Quality], lines: tuple, min_range: float) -> dict:
    """The record's fields but its scene, from :func:`_first_steps`."""
    return {"stamp": scan.stamp, "misalignment_rad": e_z, "landmarks": lines, "quality": flags,
            "min_range_m": min_range, "minimap_cell_m": cfg.minimap.cell_m,
            "way_out": way_out(beams, cfg.way_out), "points": _points(beams)}


def _first_steps(scan: LaserScan, cfg: VisionConfig, prior_e_z: float | None, exact: bool
                 ) -> Perception | tuple[Beams, float | None, frozenset[Quality], tuple, float]:
    """Steps 1, 2 and 7 (points, compass, landmarks), or the whole record of a scan with
    nothing to analyse (outside the maze, or too few returns)."""
    beams = beams_from_scan(scan, cfg.scan)
    count = beams.count
    # A valid return's range is its point's distance from the laser.
    min_range = float(beams.ranges[beams.hit].min()) if count else math.inf
    flags: set[Quality] = set()
    if is_exit(beams, cfg.exit):
        if count == 0:
            flags.add(Quality.NO_VALID_BEAMS)
        return Perception(scan.stamp, None, None, Junction(JunctionKind.EXIT), False, (),
                          frozenset(flags), min_range)
    if count < cfg.scan.min_points:
        # Blinded or broken laser: no decision point can be trusted; report a dead end so that
        # nothing drives ahead on it, and say why.
        flags.add(Quality.NO_VALID_BEAMS if count == 0 else Quality.TOO_FEW_POINTS)
        flags.add(Quality.NO_STRONG_LINE)
        return Perception(scan.stamp, None, None, Junction(JunctionKind.DEAD_END), False, (),
                          frozenset(flags), min_range)
    w = math.radians(cfg.compass.world_angle_deg)
    if cfg.landmarks.method == "hough":
        comp, lines = _hough_compass(beams, cfg, w, prior_e_z, exact)
        if comp.misalignment is None and prior_e_z is not None:
            comp, lines = _hough_compass(beams, cfg, w, None)   # nothing near the prior
    else:
        comp = compass(beams.x, beams.y, cfg.compass)
        lines = extract(beams, comp.misalignment, w, cfg.landmarks)
    return beams, comp.misalignment, frozenset(flags | comp.flags), lines, min_range


def _scene(beams: Beams, e_z: float | None, cfg: VisionConfig
           ) -> tuple[dict, Minimap, Analysis]:
    """Steps 3 to 5 (minimap, junction analysis, centring): the record's scene fields."""
    mm = build_minimap(beams, e_z if e_z is not None else 0.0, cfg.minimap)
    an = analyse(mm, cfg.junction, cfg.door)
    scene = {"junction": an.junction, "door_candidate": an.door_candidate,
             "centre_error_m": centre_error(mm, an.wall_left, an.wall_right, cfg.centring),
             "minimap": mm.grid, "wall_left_m": an.wall_left, "wall_right_m": an.wall_right}
    return scene, mm, an


def _hough_compass(beams: Beams, cfg: VisionConfig, w: float, around: float | None,
                   exact: bool = False) -> tuple[CompassResult, tuple]:
    """The compass and the wall landmarks from one line search over all points at the coarse
    angle (``around`` itself when ``exact``); the compass keeps the pieces inside its trust
    area."""
    if exact and around is not None:
        e1, votes = float(fold(around, w)), 0
    else:
        xt, yt = trust_points(beams.x, beams.y, cfg.compass)
        e1, cflags, votes = coarse_angle(xt, yt, cfg.compass, around)
    if e1 is None:
        return CompassResult(None, cflags, votes=votes), ()
    f = hough_fits(beams, e1, w, cfg.landmarks)
    h = cfg.compass.trust_half_m
    mid = 0.5 * (f["t_min"] + f["t_max"])
    ca, sa = np.cos(f["alpha"]), np.sin(f["alpha"])
    mx = f["p"] * ca - mid * sa
    my = f["p"] * sa + mid * ca
    inside = (np.abs(mx) <= h) & (np.abs(my) <= h)
    return refine_angle(e1, f, votes, cfg.compass, among=inside), from_fits(f, cfg.landmarks)


def _points(beams: Beams) -> np.ndarray:
    pts = np.column_stack((beams.x, beams.y))
    pts.setflags(write=False)
    return pts
