"""Real maps for the exploration tests, explored column by column with vertical rays."""
import numpy as np
import pytest

from entromap import VoxelMap

EPS = 0.1
SENSOR_Z = 0.35


def explore_columns(m: VoxelMap, columns, times: int = 1) -> VoxelMap:
    """Integrate, at each (i, j) column, one ray down to the floor and one up to the top layer.

    Every voxel of the column is then observed: layers 1-5 free, 0 and 6 hit.
    """
    for _ in range(times):
        for i, j in columns:
            x, y = (i + 0.5) * EPS, (j + 0.5) * EPS
            m.integrate(np.array([[x, y, 0.01], [x, y, 0.69]]), [x, y, SENSOR_Z])
    return m


@pytest.fixture(scope="module")
def quadrant_map():
    """4 x 4 x 0.7 m, explored where x < 2 and y < 2: frontiers at x = 2 and y = 2, symmetric in x <-> y."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    return explore_columns(m, [(i, j) for i in range(20) for j in range(20)])


@pytest.fixture(scope="module")
def half_map():
    """4 x 2.4 x 0.7 m, explored where x < 2: one frontier at x = 2, the unexplored side at +x."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 2.4, 0.7)))
    return explore_columns(m, [(i, j) for i in range(20) for j in range(24)])
