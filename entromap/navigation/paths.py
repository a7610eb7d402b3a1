"""Geodesic costs and paths over a traversability grid (Dijkstra's search on the grid's moves).

Dijkstra's search from the robot's cell (compiled, on the grid itself) gives the path length
to the cells (8-connected moves, diagonals √2 long, each weighed by the mean cost of the two
cells it joins), settled only as far as the goals asked for so far (a goal the start's component
of passable cells does not hold is known unreachable at once, not after every cell that is has
settled); a path is traced back from its goal along the predecessors and shortened by line of
sight to a few waypoints.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np
from scipy import ndimage

from entromap.geometry import as_xy, distance_to_segment
from entromap.navigation.traversability import Traversability

_LOS_STEP = 0.25    # line-of-sight samples per cell
_DIAGONAL = np.sqrt(2.0)
_EIGHT = np.ones((3, 3), dtype=bool)    # the search's moves: to the 8 neighbours, diagonals too


@dataclass(frozen=True)
class Path:
    """A planned path: waypoints (K, 2) from the start to the goal, m, and its length, m."""

    waypoints: np.ndarray
    length_m: float


class PathField:
    """Geodesic distances from one start over a :class:`Traversability` grid.

    The search is Dijkstra's, settled lazily: a query settles cells only until its goals are, and a
    later query resumes where the last stopped, so a selection that asks for nearby goals pays for
    the cells around the robot, not the floor. A cell's distance and predecessor are final once
    settled, and the cells settle in the order one whole search would: every answer is that
    search's, bit for bit.

    Parameters
    ----------
    grid : Traversability
    start : (2,) array
        The robot's base position, m; it must lie on the grid.
    keep_clear : sequence of ((K, 2) array, float)
        Ways the base may cross but not stop on: polylines of base positions, m, each with the
        distance, m, the base's centre keeps from it (teammates' requested ways, :class:`WayRequest`).
        Their cells are no goals, the start's included.
    """

    def __init__(self, grid: Traversability, start, keep_clear=()):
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
        self._search = _Search(cost, grid.shape, source)
        self._source = source
        self._kept_clear = kept_clear(grid, keep_clear) if keep_clear else None
        self._bottleneck = None                     # swept coverage's path maxima, for settled cells
        self._maxima_done = 0                       # how many settled cells have theirs
        self._near = {}                             # reachable_near's grown components, by cells

    @cached_property
    def distance(self) -> np.ndarray:
        """(X, Y) float64: path length from the start to each cell's centre, m; inf where no path
        exists (the whole search, settled on first use)."""
        self._search.settle(None)
        return (self._search.distance * self.grid.cell_m).reshape(self.grid.shape)

    @cached_property
    def _reachable(self) -> np.ndarray:
        """(X·Y,) bool: the cells of the start's 8-connected component of passable cells, the ones the
        search can reach: a goal outside it is known unreachable without settling every cell that is."""
        labels, _ = ndimage.label(np.isfinite(self._search.cost).reshape(self.grid.shape), structure=_EIGHT)
        labels = labels.ravel()
        return labels == labels[self._source]

    def reachable_near(self, xy, radius_m: float) -> np.ndarray:
        """(N,) bool: whether a cell of the start's component lies within about ``radius_m`` of each point
        (N, 2), m (a superset: every point within ``radius_m`` of a reachable goal is True). A goal that
        far from a point, a view's base behind its sensor say, can be reached only where this holds:
        a robot boxed in by its teammates rules out a whole map's views at once."""
        k = int(np.ceil(radius_m / self.grid.cell_m)) + 1
        if k not in self._near:                          # the component grown by k cells each way
            component = self._reachable.reshape(self.grid.shape)
            self._near[k] = ndimage.maximum_filter(component, size=2 * k + 1, mode="constant", cval=False)
        idx, _ = self.grid.cells(xy)
        i, j = (np.clip(idx[:, d], 0, self.grid.shape[d] - 1) for d in range(2))   # off the grid: its edge
        return self._near[k][i, j]

    @property
    def settled_cells(self) -> int:
        """How many cells the search has settled so far (every reachable one once :attr:`distance` is read)."""
        return self._search.settled

    def distance_to(self, xy) -> np.ndarray:
        """Path length (N,) from the start to goals at points (N, 2), m; inf off the grid, unreachable,
        or where the body does not fit (cells passable only to leave the robot's spot are no goals)."""
        return self._goals(xy)[1]

    def _goals(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """The cells (N, 2) of points (N, 2) and their :meth:`distance_to`, settled."""
        idx, inside = self.grid.cells(xy)
        out = np.full(len(idx), np.inf)
        i, j = idx[inside, 0], idx[inside, 1]
        goal = (self.grid.cost[i, j] == 1.0) | ((i == self._start_cell[0]) & (j == self._start_cell[1]))
        if self._kept_clear is not None:
            goal &= ~self._kept_clear[i, j]
        flat = i * self.grid.shape[1] + j
        if not np.all(self._search.where[flat[goal]] == -2):     # some goal not settled yet
            goal &= self._reachable[flat]
        flat = flat[goal]
        self._search.settle(flat)
        out[np.flatnonzero(inside)[goal]] = self._search.distance[flat] * self.grid.cell_m
        return idx, out

    def swept_coverage(self, xy) -> np.ndarray:
        """max E[C] (N,) the body sweeps along the path to each point's cell: over the body's band
        and footprint on every cell of the path (1 where there is no path)."""
        return self.ways(xy)[1]

    def ways(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`distance_to` and :meth:`swept_coverage` of points (N, 2), each goal looked up once."""
        idx, distance = self._goals(xy)
        s = self._search
        if self._bottleneck is None:
            self._bottleneck = np.ones(s.distance.size)
        _path_maxima(s.order, self._maxima_done, s.settled, s.predecessor, self.grid.coverage.ravel(),
                     self._bottleneck)
        self._maxima_done = s.settled
        reached = np.isfinite(distance)
        out = np.ones(len(idx))
        out[reached] = self._bottleneck[idx[reached, 0] * self.grid.shape[1] + idx[reached, 1]]
        return distance, out

    def path_to(self, goal) -> Path | None:
        """The path to ``goal`` (2,) m, shortened to a few waypoints, or None when there is none."""
        goal = as_xy(goal, "goal")
        if not np.isfinite(self.distance_to(goal)[0]):
            return None
        idx, _ = self.grid.cells(goal)
        flat = _traced(self._search.predecessor, int(np.ravel_multi_index(tuple(idx[0]), self.grid.shape)))
        cells = np.stack(np.unravel_index(flat, self.grid.shape), axis=1)
        centres = (cells + self.grid.lo + 0.5) * self.grid.cell_m
        centres[0], centres[-1] = self.start, goal
        waypoints = shorten(centres, self.grid)
        return Path(waypoints, float(np.linalg.norm(np.diff(waypoints, axis=0), axis=1).sum()))


def kept_clear(grid: Traversability, ways) -> np.ndarray:
    """(X, Y) bool: the cells of ``grid`` whose centres lie within each way's distance of its polyline
    (``ways`` as :class:`PathField`'s ``keep_clear``)."""
    out = np.zeros(grid.shape, dtype=bool)
    for points, reach in ways:
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        legs = zip(points[:-1], points[1:]) if len(points) > 1 else [(points[0], points[0])]
        for a, b in legs:
            lo = np.floor((np.minimum(a, b) - reach) / grid.cell_m).astype(np.int64) - grid.lo
            hi = np.ceil((np.maximum(a, b) + reach) / grid.cell_m).astype(np.int64) - grid.lo
            lo, hi = np.clip(lo, 0, grid.shape), np.clip(hi, 0, grid.shape)
            if np.any(hi <= lo):
                continue
            ci, cj = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
            centres = (np.stack([ci.ravel(), cj.ravel()], axis=1) + grid.lo + 0.5) * grid.cell_m
            near = distance_to_segment(centres, a, b) < reach
            out[lo[0]:hi[0], lo[1]:hi[1]] |= near.reshape(ci.shape)
    return out


class _Search:
    """The state of one Dijkstra's search from flat cell ``source`` over a grid of per-cell ``cost``
    (flat, of ``shape``), settled as far as the queries so far needed.

    ``distance`` (in cells) and ``predecessor`` (−9999 for the source and cells not reached) are
    final for the first ``settled`` cells of ``order``; ``where`` holds a cell's place in the heap,
    −1 before it is reached and −2 once settled.
    """

    def __init__(self, cost: np.ndarray, shape, source: int):
        n = cost.size
        self.cost, self.nx, self.ny = cost, int(shape[0]), int(shape[1])
        self.distance = np.full(n, np.inf)
        self.predecessor = np.full(n, -9999, dtype=np.int64)
        self.where = np.full(n, -1, dtype=np.int64)
        self.heap = np.empty(n, dtype=np.int64)
        self.order = np.empty(n, dtype=np.int64)
        self.distance[source], self.heap[0], self.where[source] = 0.0, source, 0
        self.counts = np.array([1, 0], dtype=np.int64)      # heap size, cells settled

    @property
    def settled(self) -> int:
        return int(self.counts[1])

    def settle(self, goals) -> None:
        """Go on until every flat cell of ``goals`` is settled, or no cell is left to reach (all
        cells when ``goals`` is None)."""
        if self.counts[0] == 0:
            return
        if goals is None:
            goals = np.array([-1], dtype=np.int64)
        _settle(self.cost, self.nx, self.ny, self.distance, self.predecessor, self.where, self.heap, self.order,
                self.counts, np.asarray(goals, dtype=np.int64))


@numba.njit(cache=True)
def _settle(cost, nx, ny, distance, predecessor, where, heap, order, counts, goals):
    """Dijkstra's search on the grid's 8-connected moves, each half its length in either cell, with an
    indexed binary heap (compiled: no graph is built), resumed from its state until every goal (flat
    cells; −1: all cells) is settled or the heap is empty."""
    size, settled = counts[0], counts[1]
    for g in goals:
        while size and (g < 0 or where[g] != -2):
            u = heap[0]
            where[u] = -2
            order[settled] = u
            settled += 1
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
                    nd = d + length * 0.5 * (cost[u] + cost[v])
                    if where[v] != -2 and nd < distance[v]:
                        distance[v], predecessor[v] = nd, u
                        if where[v] < 0:
                            heap[size], where[v] = v, size
                            size += 1
                        _sift_up(heap, where, distance, where[v])
    counts[0], counts[1] = size, settled


@numba.njit(cache=True)
def _path_maxima(order, done, settled, predecessor, coverage, maxima):
    """Max of ``coverage`` along each settled cell's traced-back path, for cells ``done``..``settled``
    of the settling ``order``: a cell settles after its predecessor, so one pass in that order."""
    for k in range(done, settled):
        v = order[k]
        p = predecessor[v]
        maxima[v] = coverage[v] if p < 0 else max(coverage[v], maxima[p])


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
