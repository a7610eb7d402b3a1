"""Voxel geometry of the 3-D grid Y (paper §III).

The workspace is divided into equal cubes of edge ``epsilon``. A voxel is
named by its integer index ``l = (i, j, k) = floor(x / epsilon)``; ``v(x)``
maps a point to its voxel and ``w(l)`` gives the voxel's centre. For storage
an index is packed into one signed 64-bit *key* (21 bits per axis), which
orders voxels by x, then y, then z.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from entromap.validate import check_array, positive

KEY_BITS = 21
KEY_OFFSET = 1 << (KEY_BITS - 1)        # indices in [-2**20, 2**20) fit
KEY_MASK = (1 << KEY_BITS) - 1


def as_points(points, name: str = "points") -> np.ndarray:
    """Validate an ``(N, 3)`` array of finite coordinates and return it as float64."""
    return check_array(name, points, (None, 3))


def as_point(point, name: str = "point") -> np.ndarray:
    """Validate one finite 3-vector and return it as float64."""
    return check_array(name, point, (3,))


def as_xy(position, name: str = "position") -> np.ndarray:
    """Validate one finite (x, y) floor position and return it as a float64 (2,) array."""
    arr = np.asarray(position, dtype=np.float64).reshape(-1)
    if arr.shape != (2,) or not np.isfinite(arr).all():
        raise ValueError(f"{name} must be a finite (x, y) position, got {arr.tolist()}")
    return arr


class VoxelGrid:
    """The grid Y with edge ``voxel_size`` (m), optionally clipped to axis-aligned bounds.

    Parameters
    ----------
    voxel_size : float
        Edge epsilon of a voxel, in metres (> 0).
    bounds : ((x0, y0, z0), (x1, y1, z1)) or None
        The mapped volume in metres. A voxel belongs to it when its centre does.
    """

    def __init__(self, voxel_size: float, bounds=None):
        self.voxel_size = eps = positive("voxel_size", voxel_size)
        self.bounds = None if bounds is None else _as_bounds(bounds)
        if self.bounds is not None:
            lo, hi = self.bounds
            self.lo_index = np.ceil(lo / eps - 0.5).astype(np.int64)
            self.hi_index = np.floor(hi / eps - 0.5).astype(np.int64) + 1   # exclusive
            if np.any(self.hi_index <= self.lo_index):
                raise ValueError(f"bounds {self.bounds.tolist()} hold no voxel centre at voxel_size {eps}")
            if np.any(np.abs(np.concatenate([self.lo_index, self.hi_index])) >= KEY_OFFSET):
                raise ValueError("bounds are too large for 21-bit voxel indices at this voxel_size")

    @property
    def shape(self) -> tuple[int, int, int]:
        """Number of voxels along x, y, z inside the bounds."""
        if self.bounds is None:
            raise ValueError("an unbounded grid has no shape")
        return tuple(int(n) for n in self.hi_index - self.lo_index)

    @property
    def n_voxels(self) -> int:
        """Number of voxels in the bounded region."""
        return int(np.prod(self.shape))

    def index(self, points) -> np.ndarray:
        """v(x): the integer index ``(N, 3)`` of the voxel holding each point (ValueError beyond the keys)."""
        pts = np.asarray(points, dtype=np.float64)
        self.check_keyable(pts)
        return np.floor(pts / self.voxel_size).astype(np.int64)

    def check_keyable(self, points, name: str = "points") -> None:
        """Every point's voxel index must fit a key (|index| within 2**20), or keys of distant voxels
        would wrap onto near ones: a ValueError otherwise, before anything uses them."""
        scaled = np.asarray(points, dtype=np.float64).reshape(-1, 3) / self.voxel_size
        if len(scaled) and scaled.min() >= -KEY_OFFSET and scaled.max() < KEY_OFFSET:
            return                            # the common case, in two reductions (NaN fails both)
        bad = ~np.all((scaled >= -KEY_OFFSET) & (scaled < KEY_OFFSET), axis=1)
        if bad.any():
            first = np.asarray(points, dtype=np.float64).reshape(-1, 3)[np.argmax(bad)]
            raise ValueError(f"{name}: {int(bad.sum())} point(s) lie beyond the map's reach of "
                             f"{KEY_OFFSET * self.voxel_size:g} m per axis at voxel size {self.voxel_size:g} m "
                             f"(first: {first.tolist()})")

    def centre(self, index) -> np.ndarray:
        """w(l): the centre ``(N, 3)`` of each voxel index, in metres."""
        return (np.asarray(index, dtype=np.float64) + 0.5) * self.voxel_size

    def inside(self, index) -> np.ndarray:
        """Which voxel indices ``(N, 3)`` lie in the bounds (all, when unbounded)."""
        index = np.asarray(index)
        if self.bounds is None:
            return np.ones(len(index), dtype=bool)
        return np.all((index >= self.lo_index) & (index < self.hi_index), axis=1)


def standing_sweeps(bodies) -> list:
    """Vertical cylinders ``(xy centre, radius, top z)`` standing on the floor, as bodies swept along no way."""
    return [(centre, centre, radius, top) for centre, radius, top in bodies]


def outside_swept_bodies(points: np.ndarray, sweeps) -> np.ndarray:
    """Which points lie outside every body swept along a floor segment ``(xy start, xy end, radius, top z)``:
    farther than the radius from the segment, or above the top."""
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    return _outside_swept(points, _sweeps_near(sweep_table(sweeps), points))


def sweep_table(sweeps) -> np.ndarray:
    """The sweeps ``(xy start, xy end, radius, top z)`` as rows of six floats, as the functions that take
    sweeps also take them (a receiver cutting many batches at the same bodies builds it once); a table
    is returned as it is."""
    if isinstance(sweeps, np.ndarray):
        return sweeps
    return np.array([(*start, *end, radius, top) for start, end, radius, top in sweeps],
                    dtype=np.float64).reshape(-1, 6)


def _sweeps_near(table: np.ndarray, points: np.ndarray, origin: np.ndarray | None = None) -> np.ndarray:
    """The rows of ``table`` whose bodies reach into the xy box of ``points`` (and ``origin``): one wholly
    beside it cannot hold any of them."""
    if len(points) == 0 or len(table) == 0:
        return table
    lo, hi = _xy_box(points, points[0] if origin is None else origin)
    reach = table[:, 4:5]
    near = np.all((np.minimum(table[:, 0:2], table[:, 2:4]) - reach <= hi)
                  & (np.maximum(table[:, 0:2], table[:, 2:4]) + reach >= lo), axis=1)
    return table[near]


@numba.njit(cache=True, nogil=True)
def _xy_box(points, origin):
    # compiled: numpy's reductions over a strided (N, 2) view cost more than the test they serve
    lo, hi = origin[:2].copy(), origin[:2].copy()
    for i in range(points.shape[0]):
        for a in range(2):
            lo[a] = min(lo[a], points[i, a])
            hi[a] = max(hi[a], points[i, a])
    return lo, hi


@numba.njit(cache=True, nogil=True)
def _outside_swept(points, sweeps):
    # compiled: every batch of thousands of points is tested against every teammate's way
    keep = np.ones(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        keep[i] = _outside_point(points[i, 0], points[i, 1], points[i, 2], sweeps)
    return keep


@numba.njit(cache=True, nogil=True, inline="always")
def _outside_point(x, y, z, sweeps) -> bool:
    for s in range(sweeps.shape[0]):
        ax, ay, bx, by, radius, top = sweeps[s]
        if z <= top:
            dx, dy = bx - ax, by - ay
            dd = max(dx * dx + dy * dy, 1e-12)
            px, py = x - ax, y - ay
            t = min(max((px * dx + py * dy) / dd, 0.0), 1.0)
            if math.hypot(px - t * dx, py - t * dy) < radius:
                return False
    return True


@numba.njit(cache=True, nogil=True)
def _entries(o, d, sweeps, halvings):
    # compiled: the bisection of every cut ray at once, each step a test against every sweep
    outside = np.zeros(d.shape[0])
    for k in range(d.shape[0]):
        lo, hi = 0.0, 1.0
        for _ in range(halvings):
            t = 0.5 * (lo + hi)
            if _outside_point(o[0] + t * d[k, 0], o[1] + t * d[k, 1], o[2] + t * d[k, 2], sweeps):
                lo = t
            else:
                hi = t
        outside[k] = lo
    return outside


def distance_to_segment(xy: np.ndarray, start, end) -> np.ndarray:
    """Distance of each floor point ``xy`` (N, 2) to the segment from ``start`` to ``end`` (2,), m."""
    a = np.asarray(start, dtype=np.float64)
    d = np.asarray(end, dtype=np.float64) - a
    t = np.clip((xy - a) @ d / max(float(d @ d), 1e-12), 0.0, 1.0)
    return np.hypot(*(xy - a - t[:, None] * d).T)


BISECTIONS = 20
"""Halvings of a ray's length when finding where it enters a body: 1e-6 of the ray."""


def cut_at_swept_bodies(points: np.ndarray, origin: np.ndarray, sweeps, slack_per_m2: float = 0.0
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Rays from ``origin`` to ``points`` cut where they enter a swept body (as in
    :func:`outside_swept_bodies`): the end points, those inside a body moved back to just before
    where their ray enters it, and which were cut (N bools). A body is convex, so the entry is
    found by bisection along the ray.

    ``slack_per_m2``: each end is tested as if ``slack_per_m2`` × its range² further along its ray (the
    range noise the sensor may have put it short by, a stereo head's growing with the square of the
    range), so that a return off a body's near side, noise and all, is cut too, at the entry of its
    lengthened ray or its own end, whichever is nearer; it would stay in the map as an obstacle where
    nothing stands once the robot moves on."""
    ends = np.array(points, dtype=np.float64).reshape(-1, 3)
    o = np.asarray(origin, dtype=np.float64)
    stretch, lengthened = np.ones(len(ends)), ends
    if slack_per_m2:
        stretch += slack_per_m2 * np.sqrt(np.sum((ends - o) ** 2, axis=1))
        lengthened = o + (ends - o) * stretch[:, None]
    # every point tested lies on a ray, so in the box of the origin and the lengthened ends
    table = _sweeps_near(sweep_table(sweeps), lengthened, o)
    cut = ~_outside_swept(ends, table)
    # a lengthened end may have left a body its end is in: bisect towards the end then, a body being convex
    stretch[cut] = 1.0
    if slack_per_m2:
        cut |= ~_outside_swept(lengthened, table)
    if cut.any():
        d = (ends[cut] - o) * stretch[cut, None]
        t = _entries(o, d, table, BISECTIONS) * stretch[cut]
        ends[cut] = o + np.minimum(t, 1.0)[:, None] * (ends[cut] - o)
    return ends, cut


def pack_key(ix, iy, iz):
    """Key of the voxel ``(ix, iy, iz)``: int64 scalars or arrays of one shape (x-major order).

    Plain arithmetic, so numpy runs it on arrays and :mod:`entromap.raytrace`
    compiles it for its kernels: one packing for both.
    """
    return ((ix + KEY_OFFSET) << (2 * KEY_BITS)) | ((iy + KEY_OFFSET) << KEY_BITS) | (iz + KEY_OFFSET)


def pack_keys(index) -> np.ndarray:
    """Pack integer indices ``(N, 3)`` into int64 keys (x-major order)."""
    idx = np.asarray(index, dtype=np.int64)
    return pack_key(idx[:, 0], idx[:, 1], idx[:, 2])


def unpack_key(key):
    """The voxel ``(ix, iy, iz)`` of a key (:func:`pack_key`): plain arithmetic, as that is."""
    return (((key >> (2 * KEY_BITS)) & KEY_MASK) - KEY_OFFSET, ((key >> KEY_BITS) & KEY_MASK) - KEY_OFFSET,
            (key & KEY_MASK) - KEY_OFFSET)


def unpack_keys(keys) -> np.ndarray:
    """Inverse of :func:`pack_keys`."""
    keys = np.asarray(keys, dtype=np.int64)
    out = np.empty((len(keys), 3), dtype=np.int64)
    out[:, 0], out[:, 1], out[:, 2] = unpack_key(keys)
    return out


def x_slab(keys, x0: int, x1: int) -> slice:
    """The entries of sorted ``keys`` whose voxels have x index in [x0, x1): keys are x-major, so a slice."""
    lo, hi = ((int(x) + KEY_OFFSET) << (2 * KEY_BITS) for x in (x0, x1))
    return slice(int(np.searchsorted(keys, lo)), int(np.searchsorted(keys, hi)))


def box_rows(keys, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The entries of sorted ``keys`` whose voxels lie in the (x, y) columns of the index box [lo, hi),
    any z: for each x of the box one slice ``starts[r]:stops[r]`` (keys are x-major, then y), found
    in O(width · log K) rather than by passing over the box's whole x slab."""
    x = np.arange(int(lo[0]), int(hi[0]), dtype=np.int64) + KEY_OFFSET
    y0, y1 = (np.int64(int(v) + KEY_OFFSET) << KEY_BITS for v in (lo[1], hi[1]))
    starts = np.searchsorted(keys, (x << (2 * KEY_BITS)) | y0)
    stops = np.searchsorted(keys, (x << (2 * KEY_BITS)) | y1)
    return starts.astype(np.int64), stops.astype(np.int64)


def _as_bounds(bounds) -> np.ndarray:
    try:
        arr = np.asarray(bounds, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"bounds must be ((x0, y0, z0), (x1, y1, z1)), got {bounds!r}") from exc
    if arr.shape != (2, 3) or not np.isfinite(arr).all():
        raise ValueError(f"bounds must be ((x0, y0, z0), (x1, y1, z1)) of finite numbers, got {bounds!r}")
    if np.any(arr[1] <= arr[0]):
        raise ValueError(f"bounds must have positive size on every axis, got {arr.tolist()}")
    return arr
