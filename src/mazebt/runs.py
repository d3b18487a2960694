"""Runs of True in a 1-D mask: beams in a scan, cells along a row.

Vision (framed gaps of no return, side openings), the world model (beams looking out through
the exit) and the door wait (beams that slid away) all ask where such runs start and stop.
"""

from __future__ import annotations

import numpy as np


def true_runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the runs of True in ``mask`` start, and where they stop (exclusive), in order.

    Padded with False at both ends, the mask's changes alternate: a run starts, then stops.

    Args:
        mask: a 1-D boolean array.

    Returns:
        ``(starts, stops)``, integer arrays of the same length; ``stops - starts`` are the runs'
        lengths.
    """
    edges = np.flatnonzero(np.diff(np.concatenate(([0], np.asarray(mask, dtype=np.int8), [0]))))
    return edges[::2], edges[1::2]
