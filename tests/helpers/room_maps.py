"""A small real map shared by the file-format, recording and report tests: a wall and a floor of a
4 x 4 x 2 m room seen from a row of origins, so it has occupied, free and mixed voxels."""
from __future__ import annotations

import numpy as np

from entromap import VoxelMap


def wall_and_floor_map(scans: int = 5, points: int = 3000, step_m: float = 0.3, seed: int = 0) -> VoxelMap:
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4, 4, 2)))
    rng = np.random.default_rng(seed)
    for k in range(scans):
        wall = np.column_stack([np.full(points, 3.55), rng.uniform(0, 4, points), rng.uniform(0, 2, points)])
        floor = np.column_stack([rng.uniform(0, 4, points), rng.uniform(0, 4, points), np.full(points, 0.05)])
        m.integrate(np.vstack([wall, floor]), [0.5 + step_m * k, 2.0, 1.0])
    return m
