"""Lines of sight: the distance-field skipping gives the answer of testing every sample."""
import math

import numpy as np

from entromap.explore.sight import blocking_distance, line_clear


def _every_sample_clear(s, p, blocked, origin, eps):
    """The definition: every sample a third of a voxel apart, the point's own voxel excepted."""
    target = tuple(int(math.floor((p[a] - origin[a]) / eps)) for a in range(3))
    d = p - s
    n = int(math.sqrt(float(d @ d)) / (eps / 3.0))
    for m in range(1, n):
        t = m / n
        v = tuple(int(math.floor((s[a] + t * d[a] - origin[a]) / eps)) for a in range(3))
        if all(0 <= v[a] < blocked.shape[a] for a in range(3)) and blocked[v] and v != target:
            return False
    return True


def test_skipping_agrees_with_every_sample():
    rng = np.random.default_rng(3)
    eps, origin = 0.1, np.array([-0.3, 0.2, 0.0])
    for density in (0.002, 0.02, 0.1):
        blocked = rng.random((30, 24, 8)) < density
        distance = blocking_distance(blocked)
        extent = np.array(blocked.shape) * eps
        for _ in range(400):
            # ends inside and a little outside the grid, some on voxel centres
            s, p = origin + rng.uniform(-0.2, 1.2, (2, 3)) * extent
            if rng.random() < 0.5:
                p = origin + (np.floor((p - origin) / eps) + 0.5) * eps
            assert line_clear(*s, *p, distance, origin, eps) == _every_sample_clear(s, p, blocked, origin, eps)


def test_blocking_distance():
    blocked = np.zeros((5, 5, 3), dtype=bool)
    assert (blocking_distance(blocked) == 13).all()            # nothing blocks: the grid's extent
    blocked[2, 2, 1] = True
    d = blocking_distance(blocked)
    assert d[2, 2, 1] == 0 and d[3, 3, 2] == 1 and d[0, 4, 0] == 2
