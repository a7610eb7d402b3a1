"""Geodesic costs and paths over a traversability grid (Dijkstra's search on the grid's moves).

One pass of Dijkstra's search from the robot's cell (compiled, on the grid itself) gives
the path length to every cell (8-connected moves, diagonals √2 long, each
weighed by the mean cost of the two cells it joins); a path is traced back from
its goal along the predecessors and shortened by line of sight to a few waypoints.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from entromap.geometry import as_xy
from entromap.navigation.traversability import Traversability

_LOS_STEP = 0.25    # line-of-sight samples per cell
_DIAGONAL = np.sqrt(2.0)


@dataclass(frozen=True)
class Path:
    """A planned path: waypoints (K, 2) from the start to the goal, m, and its length, m."""

    waypoints: np.ndarray
    length_m: float


class PathField:
    """Geodesic distances from one start over a :class:`Traversability` grid.

    Parameters
    ----------
    grid : Traversability
    start : (2,) array
        The robot's base position, m; it must lie on the grid.

    Attributes
    ----------
    distance : (X, Y) float64
        Path length from the start to each cell's centre, m; inf where no path exists.
    """

    def __init__(self, grid: Traversability, start):
        start = as_xy(start, "start")
        cell, inside = grid.cells(start)
        if not inside[0]:
            raise ValueError(f"start {start.tolist()} lies outside the planning grid")
        self.grid = grid
        self.start = start
        self._start_cell = tuple(int(v) for v in cell[0])
        cost = grid.cost.ravel()
        source = int(np.ravel_multi_index(self._start_cell, grid.shape))
        if not np.isfinite(cost[source]):
            cost = cost.copy()
            cost[source] = 1.0      # a robot standing where it does not fit may still leave
        distance, self._predecessor = _dijkstra(cost.reshape(grid.shape), source)
        self.distance = (distance * grid.cell_m).reshape(grid.shape)
        self._bottleneck = None

    def distance_to(self, xy) -> np.ndarray:
        """Path length (N,) from the start to goals at points (N, 2), m; inf off the grid, unreachable,
        or where the body does not fit (cells passable only to leave the robot's spot are no goals)."""
        return self._goals(xy)[1]

    def _goals(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """The cells (N, 2) of points (N, 2) and their :meth:`distance_to`."""
        idx, inside = self.grid.cells(xy)
        out = np.full(len(idx), np.inf)
        i, j = idx[inside, 0], idx[inside, 1]
        goal = (self.grid.cost[i, j] == 1.0) | ((i == self._start_cell[0]) & (j == self._start_cell[1]))
        out[inside] = np.where(goal, self.distance[i, j], np.inf)
        return idx, out

    def swept_coverage(self, xy) -> np.ndarray:
        """max E[C] (N,) the body sweeps along the path to each point's cell: over the body's band
        and footprint on every cell of the path (1 where there is no path)."""
        if self._bottleneck is None:
            self._bottleneck = self._path_maxima()
        idx, distance = self._goals(xy)
        reached = np.isfinite(distance)
        out = np.ones(len(idx))
        out[reached] = self._bottleneck[idx[reached, 0], idx[reached, 1]]
        return out

    def _path_maxima(self) -> np.ndarray:
        """Max of the grid's swept coverage along each cell's traced-back path, by pointer doubling."""
        pred = np.where(self._predecessor >= 0, self._predecessor, np.arange(self._predecessor.size))
        best = self.grid.coverage.ravel().copy()
        while True:
            nxt = pred[pred]
            best = np.maximum(best, best[pred])
            if np.array_equal(nxt, pred):
                return best.reshape(self.grid.shape)
            pred = nxt

    def path_to(self, goal) -> Path | None:
        """The path to ``goal`` (2,) m, shortened to a few waypoints, or None when there is none."""
        goal = as_xy(goal, "goal")
        if not np.isfinite(self.distance_to(goal)[0]):
            return None
        idx, _ = self.grid.cells(goal)
        flat = _traced(self._predecessor, int(np.ravel_multi_index(tuple(idx[0]), self.grid.shape)))
        cells = np.stack(np.unravel_index(flat, self.grid.shape), axis=1)
        centres = (cells + self.grid.lo + 0.5) * self.grid.cell_m
        centres[0], centres[-1] = self.start, goal
        waypoints = shorten(centres, self.grid)
        return Path(waypoints, float(np.linalg.norm(np.diff(waypoints, axis=0), axis=1).sum()))


@numba.njit(cache=True)
def _dijkstra(cost, source):
    """Path lengths (in cells) from flat cell ``source`` to every cell of a grid of per-cell ``cost``,
    and each cell's predecessor (−9999 for the source and cells with no path): Dijkstra's search on
    the grid's 8-connected moves, each half its length in either cell, with an indexed binary heap
    (compiled: no graph is built)."""
    nx, ny = cost.shape
    flat = cost.ravel()
    distance = np.full(nx * ny, np.inf)
    predecessor = np.full(nx * ny, -9999, dtype=np.int64)
    where = np.full(nx * ny, -1, dtype=np.int64)      # a cell's place in the heap; -2 once settled
    heap = np.empty(nx * ny, dtype=np.int64)
    distance[source], heap[0], where[source], size = 0.0, source, 0, 1
    while size:
        u = heap[0]
        where[u] = -2
        size -= 1
        if size:
            heap[0] = heap[size]
            where[heap[0]] = 0
            _sift_down(heap, where, distance, size)
        d, ui, uj = distance[u], u // ny, u % ny
        for di in range(-1, 2):
            for dj in range(-1, 2):
                vi, vj = ui + di, uj + dj
                if (di == 0 and dj == 0) or not (0 <= vi < nx and 0 <= vj < ny):
                    continue
                v = vi * ny + vj
                length = _DIAGONAL if di != 0 and dj != 0 else 1.0
                nd = d + length * 0.5 * (flat[u] + flat[v])
                if where[v] != -2 and nd < distance[v]:
                    distance[v], predecessor[v] = nd, u
                    if where[v] < 0:
                        heap[size], where[v] = v, size
                        size += 1
                    _sift_up(heap, where, distance, where[v])
    return distance, predecessor


@numba.njit(cache=True, inline="always")
def _sift_up(heap, where, key, k):
    v = heap[k]
    while k > 0 and key[v] < key[heap[(k - 1) // 2]]:
        heap[k] = heap[(k - 1) // 2]
        where[heap[k]] = k
        k = (k - 1) // 2
    heap[k], where[v] = v, k


@numba.njit(cache=True, inline="always")
def _sift_down(heap, where, key, size):
    k, v = 0, heap[0]
    while True:
        c = 2 * k + 1
        if c >= size:
            break
        if c + 1 < size and key[heap[c + 1]] < key[heap[c]]:
            c += 1
        if not key[heap[c]] < key[v]:
            break
        heap[k] = heap[c]
        where[heap[k]] = k
        k = c
    heap[k], where[v] = v, k


@numba.njit(cache=True)
def _traced(predecessor, end):
    """Flat cells (K,) from the start to ``end`` along the predecessors (compiled: a long path is
    thousands of cells)."""
    cells = [end]
    while predecessor[cells[-1]] >= 0:
        cells.append(predecessor[cells[-1]])
    return np.array(cells[::-1])


def shorten(points, grid: Traversability) -> np.ndarray:
    """Keep the points of a path (K, 2) where line of sight over passable cells breaks.

    From each kept point the path jumps to the farthest later point it sees, so
    a path of cell centres becomes a few straight legs through passable cells.
    """
    points = np.asarray(points, dtype=np.float64)
    return points[_kept(grid.passable_cells, _local(points, grid))]


def line_of_sight(grid: Traversability, a, b) -> bool:
    """Whether the straight leg from ``a`` to ``b`` crosses only passable cells (sampled every quarter cell)."""
    a, b = _local(np.stack([np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)]), grid)
    return _clear(grid.passable_cells, a[0], a[1], b[0], b[1])


def _local(points, grid: Traversability) -> np.ndarray:
    """Points (K, 2), m, in the grid's cell units from its cell [0, 0]."""
    return points / grid.cell_m - grid.lo


@numba.njit(cache=True)
def _kept(passable, points):
    kept = [0]
    j = 1
    while j < len(points):
        a = points[kept[-1]]
        k = j
        while k + 1 < len(points) and _clear(passable, a[0], a[1], points[k + 1, 0], points[k + 1, 1]):
            k += 1
        kept.append(k)
        j = k + 1
    return np.array(kept)


@numba.njit(cache=True)
def _clear(passable, ax, ay, bx, by) -> bool:
    nx, ny = passable.shape
    n = max(int(np.ceil(np.hypot(bx - ax, by - ay) / _LOS_STEP)), 1)
    for m in range(n + 1):
        t = m / n
        i, j = int(np.floor(ax + t * (bx - ax))), int(np.floor(ay + t * (by - ay)))
        if not (0 <= i < nx and 0 <= j < ny and passable[i, j]):
            return False
    return True
