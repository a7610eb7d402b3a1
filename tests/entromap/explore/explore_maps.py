"""Real maps for the exploration tests, explored column by column with vertical rays."""
import numpy as np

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
