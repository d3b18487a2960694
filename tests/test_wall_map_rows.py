"""The per-tick scalar path of the wall map equals its array path bit for bit."""

import math

import numpy as np

from _landmarks import seen
from mazebt.world_model.localisation import _map_observation, load_localisation_config
from mazebt.world_model.wall_map import WallMap, observation_row, observation_to_map

CFG = load_localisation_config().map
R = np.diag([0.002 ** 2, 0.003 ** 2])


def test_merge_row_equals_merge_of_the_same_observation():
    p = np.array([[4e-4, 1e-5, 2e-6], [1e-5, 3e-4, -1e-6], [2e-6, -1e-6, 1e-5]])
    pc = (p[0, 0], p[0, 1], p[0, 2], p[1, 1], p[1, 2], p[2, 2])
    for pose, seg in [((0.0, 0.0, 0.0), ((1.0, 2.0), (4.0, 2.0))),
                      ((2.0, 0.5, 1.2), ((2.5, 3.0), (2.5, -1.0))),
                      ((3.0, 1.0, -2.5), ((0.0, 2.1), (3.5, 2.1)))]:   # seen from behind
        a, b = WallMap(CFG), WallMap(CFG)
        for m in (a, b):
            m.add(observation_to_map(*_obs(((0.0, 2.0), (2.0, 2.0)), (0.0, 0.0, 0.0)),
                                     np.zeros(3), p, R))
            m.add(observation_to_map(*_obs(((2.5, 0.0), (2.5, 2.0)), (0.0, 0.0, 0.0)),
                                     np.zeros(3), p, R))
        w = seen(seg, pose)
        row = observation_row(w.alpha, w.p, *w.start, *w.end, pose, pc, R[0, 0], R[0, 1],
                              R[1, 1])
        # what the localiser merged before: the row as an observation with arrays
        mo = _map_observation(row)
        j = 0 if abs(math.sin(row[0])) > 0.7 else 1          # the wall of the same direction
        got, want = a.merge_row(j, row), b.merge(j, mo)
        assert (got.alpha, got.r, got.s0, got.s1, got.hits) == \
            (want.alpha, want.r, want.s0, want.s1, want.hits)
        np.testing.assert_array_equal(got.cov, want.cov)
        assert got.hits == 2


def _obs(seg, pose):
    w = seen(seg, pose)
    return w.alpha, w.p, w.start, w.end
