"""Module-scoped real maps shared by the exploration tests."""
import pytest

from entromap import VoxelMap
from explore_maps import EPS, explore_columns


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
