"""The planner's compiled pieces against scipy's: Dijkstra's path lengths on the grid, and the disc
dilation of the obstacles."""
import numpy as np
import pytest
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from entromap.navigation.paths import _Search
from entromap.navigation.traversability import _dilated, disc_maximum

MOVES = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]


def scipy_lengths(cost, source):
    """Path lengths over the grid's 8-connected moves, each half its length in either cell, by
    scipy's Dijkstra on the explicit graph."""
    nx, ny = cost.shape
    rows, cols, weights = [], [], []
    for i in range(nx):
        for j in range(ny):
            for di, dj in MOVES:
                if 0 <= i + di < nx and 0 <= j + dj < ny:
                    rows.append(i * ny + j)
                    cols.append((i + di) * ny + j + dj)
                    weights.append(np.hypot(di, dj) * 0.5 * (cost[i, j] + cost[i + di, j + dj]))
    graph = csr_matrix((weights, (rows, cols)), shape=(nx * ny, nx * ny))
    return dijkstra(graph, indices=source)


@pytest.mark.parametrize("seed", range(4))
def test_the_grid_search_finds_scipys_path_lengths_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    cost = np.where(rng.random((23, 17)) < 0.25, np.inf, rng.choice([1.0, 4.0], (23, 17), p=[0.9, 0.1]))
    source = int(rng.integers(cost.size))
    cost.ravel()[source] = 1.0
    search = _Search(cost.ravel(), cost.shape, source)
    search.settle(None)
    distance, predecessor = search.distance, search.predecessor
    assert np.array_equal(distance, scipy_lengths(cost, source))
    reached = np.flatnonzero(np.isfinite(distance) & (np.arange(cost.size) != source))
    assert len(reached) > 100 and predecessor[source] == -9999 and np.all(predecessor[np.isinf(distance)] == -9999)
    # each predecessor is a neighbour the cell's length is reached through
    pi, pj = np.divmod(predecessor[reached], cost.shape[1])
    ci, cj = np.divmod(reached, cost.shape[1])
    step = np.hypot(pi - ci, pj - cj)
    assert np.all((step > 0) & (step < 1.5))
    assert np.array_equal(distance[predecessor[reached]] + step * 0.5 * (cost.ravel()[reached] + cost[pi, pj]),
                          distance[reached])


@pytest.mark.parametrize("limit, cell", [(0.385, 0.1), (0.3, 0.1), (0.36, 0.05), (0.1, 0.1), (0.52, 0.1)])
def test_the_disc_dilation_is_scipys(limit, cell):
    rng = np.random.default_rng(0)
    r = int(np.ceil(limit / cell))
    d = np.arange(-r, r + 1, dtype=np.float64)
    disc = ~(np.sqrt(d[:, None] ** 2 + d[None, :] ** 2) * cell > limit)
    for _ in range(5):
        mask = rng.random((60, 50)) < 0.02
        mask[0, :] = True
        assert np.array_equal(_dilated(mask, disc), ndimage.binary_dilation(mask, structure=disc))


@pytest.mark.parametrize("radius", [1.0, 3.9, 6.5])
def test_the_disc_maximum_over_the_box_off_the_background_is_the_whole_grids(radius):
    """Filtering only round the cells off the background gives the whole grid's maximum, boxes touching
    the grid's edges and no box at all included."""
    rng = np.random.default_rng(1)
    for box in [((10, 12), (14, 20)), ((0, 0), (5, 3)), ((30, 40), (40, 50)), ((0, 20), (40, 22)), None]:
        values = np.full((40, 50), 0.5)
        if box is not None:
            lo, hi = box
            values[lo[0]:hi[0], lo[1]:hi[1]] = rng.choice([0.1, 0.3, 0.5, 0.9], size=(hi[0] - lo[0], hi[1] - lo[1]))
        assert np.array_equal(disc_maximum(values, radius, background=0.5), disc_maximum(values, radius))
