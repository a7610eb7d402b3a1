"""Where the robot's body fits: a 2-D traversability grid over the floor, from the robot's own map.

A floor cell (a voxel column of the map, or a square of them on a fine map:
:func:`cells_per_side`) is an obstacle when a voxel of the body's height band —
above ``ground_clearance``, below the body's top — is believed covered
(:meth:`entromap.VoxelMap.observed_covered`: ``min_returns`` rays returned from it
(one, by default), and its E[C] is above the sensor model's
``obstacle_coverage``), or when a teammate's body
stands on it (at its reported current position). The body fits on a cell when no
obstacle cell lies within ``radius + margin`` of it (the obstacles dilated by that
disc: a distance transform's threshold); the map's bounds are walls. Unobserved
columns are traversable (optimistic: the plan is remade as the map fills) or
obstacles, by parameter.

The robot's own footprint never blocks itself: evidence inside the body where
it stands is the robot's own noise (or a teammate's scan of it), so it is
ignored, and cells around the robot that the inflation alone blocks, and that
are no nearer an obstacle than it is, stay passable at a higher cost, so that
a robot closer than the margin to an obstacle can leave (but not close in).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np
from scipy import ndimage

from entromap.body import RobotBody
from entromap.geometry import as_xy, box_rows
from entromap.raytrace import voxel_of
from entromap.sensor_model import PRIOR_COVERAGE, believed_covered
from entromap.validate import integer, one_of

UNKNOWN_CELLS = ("traversable", "blocked")
ESCAPE_COST = 4.0
"""Cost per metre, relative to free cells, of the cells around the robot that only the margin blocks."""
_TOL = 1e-9


@dataclass(frozen=True)
class Obstacle:
    """A disc the body must keep out of (m): a teammate's body at its reported position, or what
    the platform's sonars stopped it at."""

    xy: tuple[float, float]
    radius_m: float


class Traversability:
    """The floor grid of a map for one body.

    Parameters
    ----------
    m : entromap.VoxelMap
        The robot's own map.
    body : RobotBody
    margin_m : float
        Clearance kept beyond the body's radius, m.
    ground_clearance_m : float
        Height above the floor below which voxels do not obstruct the body, m.
    position : (2,) array, optional
        Where the robot's base stands now (its footprint never blocks itself).
    obstacles : sequence of Obstacle
        Teammates' bodies.
    unknown : str
        ``"traversable"`` or ``"blocked"``, for columns with no observed voxel in the band.
    min_returns : int
        Rays that must have returned from a band voxel for it to obstruct (1: any, as
        :meth:`entromap.VoxelMap.observed_covered`).
    region : ((i0, j0), (i1, j1)), optional
        Voxel-column index box (``i1, j1`` exclusive); the map's bounds by default (required when
        unbounded).

    Attributes
    ----------
    lo : (2,) int64
        Global index of cell [0, 0], in cells of ``cell_m`` (the map's voxel columns, merged
        :func:`cells_per_side` to a side).
    cell_m : float
        A cell's side, m.
    obstacle : (X, Y) bool
        Cells holding an obstacle.
    clearance : (X, Y) float64
        Distance from each cell's centre to the nearest obstacle cell's centre, m.
    fit_m : float
        The clearance a cell needs for the body to fit on it, m.
    cost : (X, Y) float64
        Cost per metre of crossing a cell: 1 where the body fits, :data:`ESCAPE_COST`
        around the robot where only the margin blocks it, inf elsewhere.
    passable_cells : (X, Y) bool
        Where the body may stand or pass: a finite cost.
    """

    def __init__(self, m, body: RobotBody, margin_m: float, ground_clearance_m: float, position=None,
                 obstacles=(), unknown: str = "traversable", region=None, min_returns: int = 1):
        one_of("unknown cells", unknown, UNKNOWN_CELLS)
        integer("min_returns", min_returns, 1)
        grid = m.grid
        eps = grid.voxel_size
        merge = cells_per_side(body, eps)
        self.cell_m = merge * eps
        self.body = body
        self.reach_m = body.radius_m + margin_m
        if region is None:
            if grid.bounds is None:
                raise ValueError("an unbounded map needs an explicit planning region")
            region = (grid.lo_index[:2], grid.hi_index[:2])
        lo2, hi2 = (np.asarray(v, dtype=np.int64).reshape(2) for v in region)
        if np.any(hi2 <= lo2):
            raise ValueError(f"planning region {lo2.tolist()}..{hi2.tolist()} holds no cell")
        lo2, hi2 = lo2 // merge, -(-hi2 // merge)
        self.lo, self.shape = lo2, tuple(int(n) for n in hi2 - lo2)
        floor = float(grid.bounds[0, 2]) if grid.bounds is not None else 0.0
        k0 = int(np.floor((floor + ground_clearance_m) / eps + _TOL))
        k1 = int(np.floor((floor + body.height_m) / eps - _TOL))
        if grid.bounds is not None:
            k0, k1 = max(k0, int(grid.lo_index[2])), min(k1, int(grid.hi_index[2]) - 1)
        k1 = max(k0, k1)
        coverage, covered, observed = _band_columns(m, lo2, hi2, k0, k1, merge, min_returns)
        here = np.zeros(self.shape, dtype=bool)
        if position is not None:
            p = as_xy(position)
            here = self.disc(p, body.radius_m)
            coverage = np.where(here, np.minimum(coverage, PRIOR_COVERAGE), coverage)
            covered &= ~here
        obstacle = covered
        if unknown == "blocked":
            obstacle |= ~observed & ~here
        for ob in obstacles:      # a disc, and at least the cell holding its centre
            box, inside = self._disc_box(ob.xy, ob.radius_m)
            if box is not None:
                obstacle[box] |= inside
            cell, on_grid = self.cells(ob.xy)
            if on_grid[0]:
                obstacle[cell[0, 0], cell[0, 1]] = True
        self.obstacle = obstacle
        # an obstacle anywhere in a merged cell is measured from the cell's centre: allow for the offset
        self.fit_m = (self.reach_m + (merge - 1) * eps / np.sqrt(2)) * (1 + _TOL)
        fits = self.clearance_above(self.fit_m)
        self.cost = np.where(fits, 1.0, np.inf)
        if position is not None:
            around = self.disc(p, self.reach_m) & ~fits & ~obstacle
            cell, on_grid = self.cells(p)
            if on_grid[0] and around.any():      # leaving, not closing in: no nearer an obstacle than it stands
                box, near = self._clearance_near(cell[0], self.reach_m + self.fit_m)
                here_c = near[cell[0, 0] - box[0].start, cell[0, 1] - box[1].start]
                around[box] &= near >= here_c - 0.5 * self.cell_m
            self.cost[around] = ESCAPE_COST
        self.passable_cells = np.isfinite(self.cost)
        self._band = coverage

    @cached_property
    def clearance(self) -> np.ndarray:
        """Distance (X, Y) from each cell's centre to the nearest obstacle cell's centre, m (the bounds
        are walls); made when first asked for (the planner reads it only in a window round a robot
        standing close in, :meth:`_clearance_near`)."""
        return self._clearance_within((slice(0, self.shape[0]), slice(0, self.shape[1])))

    def _clearance_near(self, cell, reach_m: float) -> tuple[tuple[slice, slice], np.ndarray]:
        """:attr:`clearance` over the window of cells within ``reach_m`` (and two cells more) of ``cell``
        (2,): the window, and values exact wherever the nearest obstacle lies in it (at ``cell`` when its
        clearance is under the window's half side, and at every cell within ``reach_m`` whose clearance
        is under the rest), elsewhere no less than the clearance. The distance transform of one window
        instead of the grid: a robot needs it only where it stands close in."""
        k = int(np.ceil(reach_m / self.cell_m)) + 2
        lo, hi = np.maximum(np.asarray(cell) - k, 0), np.minimum(np.asarray(cell) + k + 1, self.shape)
        box = (slice(int(lo[0]), int(hi[0])), slice(int(lo[1]), int(hi[1])))
        return box, self._clearance_within(box)

    def _clearance_within(self, box: tuple[slice, slice]) -> np.ndarray:
        """Distance from each cell's centre of ``box`` to the nearest obstacle cell's centre in it, m: the
        grid's bounds are walls where the box meets them, its other sides open."""
        edges = [(int(box[d].start == 0), int(box[d].stop == self.shape[d])) for d in range(2)]
        free = np.pad(~self.obstacle[box], edges, constant_values=False)
        near = ndimage.distance_transform_edt(free) * self.cell_m
        return near[edges[0][0]:near.shape[0] - edges[0][1], edges[1][0]:near.shape[1] - edges[1][1]]

    def clearance_above(self, limit_m: float) -> np.ndarray:
        """``clearance > limit_m`` (X, Y), without the distance transform: the obstacles (and the
        bounds) dilated by the cells at most ``limit_m`` from a centre, measured as :attr:`clearance`
        measures them, so that the two agree bit for bit."""
        r = int(np.ceil(limit_m / self.cell_m))
        d = np.arange(-r, r + 1, dtype=np.float64)
        near = ~(np.sqrt(d[:, None] ** 2 + d[None, :] ** 2) * self.cell_m > limit_m)
        return ~_dilated(np.pad(self.obstacle, 1, constant_values=True), near)[1:-1, 1:-1]

    @cached_property
    def coverage(self) -> np.ndarray:
        """max E[C] (X, Y) over the band of the cells within ``radius + margin``: what the body sweeps
        standing on each cell (for eq. 30); made when first asked for, as plans alone need none."""
        return disc_maximum(self._band, self.reach_m / self.cell_m, background=PRIOR_COVERAGE)

    def centres(self) -> np.ndarray:
        """Cell centres (X, Y, 2), m."""
        i = (np.arange(self.shape[0]) + self.lo[0] + 0.5) * self.cell_m
        j = (np.arange(self.shape[1]) + self.lo[1] + 0.5) * self.cell_m
        return np.stack(np.meshgrid(i, j, indexing="ij"), axis=-1)

    def disc(self, xy, radius_m: float) -> np.ndarray:
        """Cells (X, Y) whose centres lie within ``radius_m`` of ``xy`` (2,), m; measured only in the
        disc's bounding box (none for a point that is not finite)."""
        out = np.zeros(self.shape, dtype=bool)
        box, inside = self._disc_box(xy, radius_m)
        if box is not None:
            out[box] = inside
        return out

    def _disc_box(self, xy, radius_m: float):
        """:meth:`disc` within its bounding box on the grid: the box (two slices) and the cells in it,
        or (None, None) when it holds none."""
        xy = np.asarray(xy, dtype=np.float64).reshape(2)
        r = radius_m * (1 + _TOL)
        if not (np.all(np.isfinite(xy)) and np.isfinite(r)):
            return None, None
        lo = np.maximum(np.floor((xy - r) / self.cell_m).astype(np.int64) - self.lo - 1, 0)
        hi = np.minimum(np.ceil((xy + r) / self.cell_m).astype(np.int64) - self.lo + 1, self.shape)
        if np.any(hi <= lo):
            return None, None
        i = (np.arange(lo[0], hi[0]) + self.lo[0] + 0.5) * self.cell_m
        j = (np.arange(lo[1], hi[1]) + self.lo[1] + 0.5) * self.cell_m
        return (slice(lo[0], hi[0]), slice(lo[1], hi[1])), np.hypot(i[:, None] - xy[0], j[None, :] - xy[1]) <= r

    def cells(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """Local cell indices (N, 2) of points (N, 2), and which of them lie on the grid."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return _cells(xy, self.cell_m, self.lo[0], self.lo[1], self.shape[0], self.shape[1])


def _dilated(mask: np.ndarray, disc: np.ndarray) -> np.ndarray:
    """``mask`` (X, Y) dilated by the symmetric, convex-by-rows structure ``disc`` (2r + 1, 2r + 1), as
    :func:`scipy.ndimage.binary_dilation` dilates it: each run of masked cells along y stamps, on every
    row of the disc, the run widened by that row's half-width. The cost grows with the masked cells
    (the obstacles seen), not with the grid."""
    r = disc.shape[0] // 2
    half = np.array([int(np.flatnonzero(row).max(initial=r - 1)) - r for row in disc[r:]], dtype=np.int64)
    return _stamped_runs(np.ascontiguousarray(mask, dtype=np.bool_), half)


@numba.njit(cache=True)
def _stamped_runs(mask, half):
    """:func:`_dilated`'s stamping: ``half[d]`` is the half-width of the disc's rows ±d (−1: empty)."""
    nx, ny = mask.shape
    r = len(half) - 1
    out = np.zeros((nx, ny), dtype=np.bool_)
    for i in range(nx):
        j = 0
        while j < ny:
            if not mask[i, j]:
                j += 1
                continue
            j0 = j
            while j < ny and mask[i, j]:
                j += 1
            for d in range(-r, r + 1):
                h, row = half[abs(d)], i + d
                if h >= 0 and 0 <= row < nx:
                    out[row, max(j0 - h, 0):min(j + h, ny)] = True
    return out


@numba.njit(cache=True)
def _cells(xy, cell_m, lo0, lo1, nx, ny):
    """:meth:`Traversability.cells`, compiled (a selection asks for thousands of goals several times):
    0 for points that are not finite."""
    idx = np.zeros((xy.shape[0], 2), dtype=np.int64)
    inside = np.zeros(xy.shape[0], dtype=np.bool_)
    for k in range(xy.shape[0]):
        i, j = np.floor(xy[k, 0] / cell_m) - lo0, np.floor(xy[k, 1] / cell_m) - lo1
        if abs(i) < 2.0 ** 62 and abs(j) < 2.0 ** 62:     # finite, and an index
            idx[k, 0], idx[k, 1] = int(i), int(j)
            inside[k] = 0 <= i < nx and 0 <= j < ny
    return idx, inside


def cells_per_side(body: RobotBody, voxel_size: float) -> int:
    """How many voxel columns a side of a planning cell merges: the most that keep a cell at most half
    the body's radius across (1 at ε = 0.1 m for a Scout, 2 at 0.05 m). A finer grid places the body
    no better than its margin does, and costs the planner with the square of its resolution."""
    return max(1, int(np.floor(body.radius_m / (2.0 * voxel_size) + _TOL)))


def _band_columns(m, lo, hi, k0: int, k1: int, merge: int, min_returns: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per floor cell of the box [lo, hi) (cells of ``merge`` × ``merge`` voxel columns): the largest
    E[C] in the layers k0..k1 (at least 0.5, the prior, where one of them is unobserved), whether one
    of them is believed covered with ``min_returns`` returns, and whether any of them is observed;
    from the stored voxels."""
    shape = tuple(int(n) for n in hi - lo)
    table = m.model.tables(m.bins)[1]
    cell_i, cell_j = (np.arange(n * merge) // merge for n in shape)     # a voxel column's cell, looked up
    keys = m.observed_keys()
    starts, stops = box_rows(keys, lo * merge, hi * merge)
    largest, any_covered, seen = _columns(keys, m.observed_counts(), starts, stops, table, m.model.obstacle_coverage,
                                          lo[0] * merge, lo[1] * merge, k0, k1, cell_i, cell_j, min_returns)
    with_prior = np.where(seen < merge * merge * (k1 - k0 + 1), np.maximum(largest, PRIOR_COVERAGE), largest)
    return with_prior, any_covered, seen > 0


@numba.njit(cache=True)
def _columns(keys, counts, starts, stops, coverage_table, obstacle_coverage, lo0, lo1, k0, k1, cell_i, cell_j,
             min_returns):
    """One pass over the stored voxels ``keys`` of the rows ``starts[r]:stops[r]`` (:func:`box_rows`: the
    voxel columns from ``(lo0, lo1)``, in cells ``cell_i``, ``cell_j``): per cell, the band's largest E[C],
    whether one is believed covered (with ``min_returns`` returns), and how many are observed (E[C] from
    the model's table, as VoxelMap.observed_coverage)."""
    largest = np.zeros((cell_i[-1] + 1, cell_j[-1] + 1))
    any_covered = np.zeros(largest.shape, dtype=np.bool_)
    seen = np.zeros(largest.shape, dtype=np.int64)
    for r in range(starts.shape[0]):
        for v in range(starts[r], stops[r]):
            x, y, z = voxel_of(keys[v])
            if z < k0 or z > k1:
                continue
            i, j = cell_i[x - lo0], cell_j[y - lo1]
            c = coverage_table[counts[v, 0], counts[v, 1]]
            largest[i, j] = max(largest[i, j], c)
            any_covered[i, j] |= believed_covered(counts[v, 0], c, obstacle_coverage) and counts[v, 0] >= min_returns
            seen[i, j] += 1
    return largest, any_covered, seen


# Half-widths (along x, along y) of rectangles whose union covers a disc of radius 1 and reaches at
# most 0.6 % beyond it: a maximum over the disc in ten separable one-dimensional passes.
_DISC_RECTANGLES = ((1.0, 0.1), (0.1, 1.0), (0.95, 0.31), (0.31, 0.95), (0.81, 0.59), (0.59, 0.81))


def disc_maximum(values, radius_cells: float, background: float | None = None) -> np.ndarray:
    """Maximum of ``values`` (X, Y) over a disc of ``radius_cells`` around each cell (cells within
    the radius, centre to centre, slightly more at the rim); beyond the grid counts as 1.

    With ``background``, the filters run only over the box of cells holding another value (and the
    disc's reach round it): elsewhere the maximum is the background's, or 1 where the disc leaves
    the grid. The cost then grows with the part of the floor observed, not with the grid."""
    values = np.asarray(values, dtype=np.float64)
    halves = [(int(np.floor(a * radius_cells + _TOL)), int(np.floor(b * radius_cells + _TOL)))
              for a, b in _DISC_RECTANGLES]
    if background is None:
        return _rectangle_maxima(values, halves)
    other = values != background
    rows, cols = np.flatnonzero(other.any(axis=1)), np.flatnonzero(other.any(axis=0))
    shape = np.array(values.shape)
    out = np.full(values.shape, background)
    reach_i, reach_j = (max(h[d] for h in halves) for d in range(2))      # the disc leaves the grid: 1
    i, j = np.arange(shape[0]), np.arange(shape[1])
    out[(i < reach_i) | (i >= shape[0] - reach_i), :] = 1.0
    out[:, (j < reach_j) | (j >= shape[1] - reach_j)] = 1.0
    if len(rows):
        reach = max(max(h) for h in halves)
        lo, hi = np.array([rows[0], cols[0]]), np.array([rows[-1], cols[-1]]) + 1
        inner_lo, inner_hi = np.maximum(lo - reach, 0), np.minimum(hi + reach, shape)
        outer_lo, outer_hi = np.maximum(lo - 2 * reach, 0), np.minimum(hi + 2 * reach, shape)
        part = _rectangle_maxima(values[outer_lo[0]:outer_hi[0], outer_lo[1]:outer_hi[1]], halves)
        a, b = inner_lo - outer_lo, inner_hi - outer_lo
        out[inner_lo[0]:inner_hi[0], inner_lo[1]:inner_hi[1]] = part[a[0]:b[0], a[1]:b[1]]
    return out


def _rectangle_maxima(values, halves) -> np.ndarray:
    """Maximum of ``values`` over the union of the rectangles of half-widths ``halves`` round each
    cell, beyond the grid counting as 1: two one-dimensional passes a rectangle."""
    out = np.full(values.shape, -np.inf)
    for ha, hb in halves:
        part = ndimage.maximum_filter1d(values, 2 * ha + 1, axis=0, mode="constant", cval=1.0)
        out = np.maximum(out, ndimage.maximum_filter1d(part, 2 * hb + 1, axis=1, mode="constant", cval=1.0))
    return out
