"""Geodesic costs and paths over a traversability grid (scikit-image's minimum-cost paths).

One pass of :class:`skimage.graph.MCP_Geometric` from the robot's cell gives
the path length to every cell (8-connected moves, diagonals √2 long); a path is
traced back from its goal and shortened by line of sight to a few waypoints.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from skimage.graph import MCP_Geometric

from entromap.geometry import as_xy
from entromap.navigation.traversability import Traversability

_LOS_STEP = 0.25    # line-of-sight samples per cell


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
    goals : (N, 2) array, optional
        Stop once these are reached (one plan), rather than costing every cell.

    Attributes
    ----------
    distance : (X, Y) float64
        Path length from the start to each cell's centre, m; inf where no path exists.
    """

    def __init__(self, grid: Traversability, start, goals=None):
        start = as_xy(start, "start")
        cell, inside = grid.cells(start)
        if not inside[0]:
            raise ValueError(f"start {start.tolist()} lies outside the planning grid")
        self.grid = grid
        self.start = start
        self._start_cell = tuple(int(v) for v in cell[0])
        cost = np.array(grid.cost, order="F")      # MCP walks the grid in Fortran order: no second copy
        if not np.isfinite(cost[self._start_cell]):
            cost[self._start_cell] = 1.0      # a robot standing where it does not fit may still leave
        self._mcp = MCP_Geometric(cost, fully_connected=True)
        self._offsets = np.asarray(self._mcp.offsets, dtype=np.int64)    # a cell's from its predecessor
        ends = None
        if goals is not None:
            idx, inside = grid.cells(goals)
            ends = [tuple(int(v) for v in c) for c in idx[inside]] or None
        cumulative, traceback = self._mcp.find_costs([self._start_cell], ends=ends, find_all_ends=True)
        self.distance = np.where(np.isfinite(cumulative), cumulative * grid.cell_m, np.inf)
        self._traceback = traceback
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
        shape = self.grid.shape
        flat = np.arange(int(np.prod(shape)))
        tb = self._traceback.reshape(-1).astype(np.int64)
        pred = flat.copy()
        step = tb >= 0
        ij = np.stack(np.unravel_index(flat[step], shape), axis=1) - self._offsets[tb[step]]
        pred[step] = np.ravel_multi_index(ij.T, shape)
        best = self.grid.coverage.reshape(-1).copy()
        while True:
            nxt = pred[pred]
            best = np.maximum(best, best[pred])
            if np.array_equal(nxt, pred):
                return best.reshape(shape)
            pred = nxt

    def path_to(self, goal) -> Path | None:
        """The path to ``goal`` (2,) m, shortened to a few waypoints, or None when there is none."""
        goal = as_xy(goal, "goal")
        if not np.isfinite(self.distance_to(goal)[0]):
            return None
        idx, _ = self.grid.cells(goal)
        cells = _traced(self._traceback, self._offsets, idx[0, 0], idx[0, 1])
        centres = (cells + self.grid.lo + 0.5) * self.grid.cell_m
        centres[0], centres[-1] = self.start, goal
        waypoints = shorten(centres, self.grid)
        return Path(waypoints, float(np.linalg.norm(np.diff(waypoints, axis=0), axis=1).sum()))


@numba.njit(cache=True)
def _traced(traceback, offsets, i, j):
    """Cells (K, 2) from the start to cell (i, j), following each cell's offset from its predecessor
    (as ``MCP.traceback``, compiled: a long path is thousands of cells)."""
    cells = [(i, j)]
    while traceback[i, j] >= 0:
        k = traceback[i, j]
        i, j = i - offsets[k, 0], j - offsets[k, 1]
        cells.append((i, j))
    out = np.empty((len(cells), 2), dtype=np.int64)
    for n in range(len(cells)):
        out[len(cells) - 1 - n, 0], out[len(cells) - 1 - n, 1] = cells[n]
    return out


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
