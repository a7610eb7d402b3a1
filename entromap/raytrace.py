"""Exact voxel traversal of rays (Amanatides & Woo 3-D DDA), compiled with numba.

A ray from ``origin`` to an end point visits every voxel it crosses with a
segment of positive length. Where the ray leaves a voxel through an edge or a
corner, the tied axes step together, so no voxel touched at a single point is
visited. Rays are clipped to the grid's bounds before traversal.

References
----------
J. Amanatides and A. Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing",
Eurographics 1987.
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from entromap.geometry import VoxelGrid, pack_key, unpack_key

_EMPTY = -1
_TIE = 1e-9   # relative tolerance (in voxels) under which boundary crossings count as simultaneous


key_of = numba.njit(cache=True, inline="always")(pack_key)
""":func:`entromap.geometry.pack_key` compiled, for kernels that look voxels up by key."""
voxel_of = numba.njit(cache=True, inline="always")(unpack_key)
""":func:`entromap.geometry.unpack_key` compiled, for kernels that read the stored keys."""


class RayArgs(NamedTuple):
    """The grid and the measurement limits every ray kernel takes, as one argument (build it with
    :func:`ray_args`); numba passes it as one immutable tuple of scalars."""

    eps: float
    """Voxel edge, m."""
    lo: tuple[float, float, float]
    """Lower corner of the bounds' voxels, m (zeros when unbounded)."""
    hi: tuple[float, float, float]
    """Upper corner, m."""
    bounded: bool
    """Whether rays are clipped to [lo, hi]."""
    lo_idx: tuple[int, int, int]
    """The bounds' voxel index box [lo_idx, hi_idx)."""
    hi_idx: tuple[int, int, int]
    max_range: float
    """Rays longer than this are truncated there and carry no hit, m; 0 for no limit."""
    free_margin: float
    """Length in front of each end point that receives no free evidence, m."""


@numba.njit(cache=True, inline="always")
def _slot(key, mask):
    # splitmix64's finaliser: every bit of the key (x sits in the top bits) reaches the slot
    z = np.uint64(key)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return np.int64(z ^ (z >> np.uint64(31))) & mask


_HIT_COL, _FREE_COL = 0, 1   # columns of a count pair, as in VoxelMap's store


@numba.njit(cache=True, nogil=True)
def _set_slot(keys, key):
    """Slot of ``key`` in an open-addressing set, claiming an empty one if absent; (slot, is_new)."""
    mask = len(keys) - 1
    i = _slot(key, mask)
    while True:
        k = keys[i]
        if k == key:
            return i, False
        if k == _EMPTY:
            keys[i] = key
            return i, True
        i = (i + 1) & mask


@numba.njit(cache=True, nogil=True)
def _set_count(keys, counts, key, col, cap):
    """Add one observation of class column ``col`` to ``key``, at most ``cap``. Returns 1 if the key is new."""
    i, new = _set_slot(keys, key)
    if counts[i, col] < cap:
        counts[i, col] += 1
    return 1 if new else 0


@numba.njit(cache=True, nogil=True)
def _grow(keys, counts):
    new_keys = np.full(2 * len(keys), _EMPTY, dtype=np.int64)
    new_counts = np.zeros((2 * len(keys), 2), dtype=np.uint8)
    for i in range(len(keys)):
        if keys[i] != _EMPTY:
            j, _ = _set_slot(new_keys, keys[i])
            new_counts[j, 0] = counts[i, 0]
            new_counts[j, 1] = counts[i, 1]
    return new_keys, new_counts


@numba.njit(cache=True, nogil=True)
def _set_lookup(keys, counts, sorted_keys, hit_wins):
    """The count pairs of ``sorted_keys`` (all present in the set), hit-wins applied if asked."""
    out = np.empty((len(sorted_keys), 2), dtype=np.uint8)
    for j in range(len(sorted_keys)):
        i, _ = _set_slot(keys, sorted_keys[j])
        out[j, 0] = counts[i, 0]
        out[j, 1] = 0 if hit_wins and counts[i, 0] > 0 else counts[i, 1]
    return out


@numba.njit(cache=True, nogil=True)
def _clip(o, d, length, lo, hi):
    """Slab test: the parameter interval [t0, t1] of o + t·d, t in [0, length], inside [lo, hi]."""
    t0 = 0.0
    t1 = length
    for a in range(3):
        if d[a] == 0.0:
            if o[a] < lo[a] or o[a] > hi[a]:
                return 1.0, 0.0
        else:
            ta = (lo[a] - o[a]) / d[a]
            tb = (hi[a] - o[a]) / d[a]
            if ta > tb:
                ta, tb = tb, ta
            t0 = max(t0, ta)
            t1 = min(t1, tb)
    return t0, t1


@numba.njit(cache=True, inline="always")
def _axis_setup(o, d, idx, eps):
    """Step direction, parameter of the first boundary crossing, and spacing of crossings on one axis."""
    if d > 0:
        return 1, ((idx + 1) * eps - o) / d, eps / d
    if d < 0:
        return -1, (idx * eps - o) / d, -eps / d
    return 0, np.inf, np.inf


_NO_DENSE = np.zeros((0, 2), dtype=np.uint8)
_NO_BOX = np.zeros(3, dtype=np.int64)


@numba.njit(cache=True, inline="always")
def _first_voxel(o, d, t0, t1, eps):
    """The voxel (ix, iy, iz) the unit ray o + t·d is in just after t0, then each axis's step, next
    boundary and spacing (:func:`_axis_setup`), x's, y's, z's."""
    tm = t0 + 1e-12 * eps if t1 > t0 else t0
    ix = np.int64(np.floor((o[0] + tm * d[0]) / eps))
    iy = np.int64(np.floor((o[1] + tm * d[1]) / eps))
    iz = np.int64(np.floor((o[2] + tm * d[2]) / eps))
    sx, tx, dx = _axis_setup(o[0], d[0], ix, eps)
    sy, ty, dy = _axis_setup(o[1], d[1], iy, eps)
    sz, tz, dz = _axis_setup(o[2], d[2], iz, eps)
    return ix, iy, iz, sx, tx, dx, sy, ty, dy, sz, tz, dz


@numba.njit(cache=True, nogil=True)
def _walk(o, d, t0, t1, eps, free_len, out_idx, dense=_NO_DENSE, box_lo=_NO_BOX, box_hi=_NO_BOX, cap=0,
          end=(0, 0, 0)):
    """DDA over [t0, t1] of the unit ray o + t·d; writes visited voxel indices.

    Returns the number of voxels written and how many of them the ray leaves
    before ``free_len`` (a prefix, since voxels are visited in order).

    With a non-empty ``dense`` count array over the index box [box_lo, box_hi)
    (C order), nothing is written: each voxel of the box the ray leaves before
    ``free_len`` gets a free count, at most ``cap``, except the ray's ``end`` voxel
    (a ray ending on a voxel's far face ends in it, it does not cross it), and the
    walk stops there.
    Counting on the fly saves writing and re-reading every visit, which is most
    of the cost of short rays.
    """
    counting = dense.shape[0] > 0
    ny = box_hi[1] - box_lo[1]
    nz = box_hi[2] - box_lo[2]
    limit = int((t1 - t0) / eps * 1.7321) + 4 if counting else out_idx.shape[0]
    ix, iy, iz, sx, tx, dx, sy, ty, dy, sz, tz, dz = _first_voxel(o, d, t0, t1, eps)
    n = 0
    n_free = 0
    tol = _TIE * eps
    f = ((ix - box_lo[0]) * ny + iy - box_lo[1]) * nz + iz - box_lo[2]     # flat index in the box
    x0, y0, z0, x1, y1, z1 = box_lo[0], box_lo[1], box_lo[2], box_hi[0], box_hi[1], box_hi[2]
    free_end = free_len + tol
    while n < limit:
        t_exit = min(tx, min(ty, tz))
        if counting:
            if t_exit > free_end:
                break
            if (x0 <= ix < x1 and y0 <= iy < y1 and z0 <= iz < z1 and dense[f, _FREE_COL] < cap
                    and not (ix == end[0] and iy == end[1] and iz == end[2])):
                dense[f, _FREE_COL] += 1
        else:
            out_idx[n, 0] = ix
            out_idx[n, 1] = iy
            out_idx[n, 2] = iz
        n += 1
        if t_exit <= free_end:
            n_free = n
        if t_exit >= t1 - tol:
            break
        # every axis whose boundary the ray crosses at t_exit steps: edges and corners are crossed at once
        if tx <= t_exit + tol:
            ix += sx
            tx += dx
            f += sx * ny * nz
        if ty <= t_exit + tol:
            iy += sy
            ty += dy
            f += sy * nz
        if tz <= t_exit + tol:
            iz += sz
            tz += dz
            f += sz
    return n, n_free


@numba.njit(cache=True, inline="always")
def _ray_setup(origin, end, a, surface):
    """One measurement ray's end voxel, unit direction, clipped interval [t0, t1], free length and hit flag.

    A ray whose end is no ``surface`` (cut short at something not to be mapped) has
    its free evidence end as a hit's does, and no hit."""
    eps, max_range = a.eps, a.max_range
    e = (np.int64(np.floor(end[0] / eps)), np.int64(np.floor(end[1] / eps)), np.int64(np.floor(end[2] / eps)))
    d0, d1, d2 = end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]
    length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if length == 0.0:
        return e, (0.0, 0.0, 0.0), 0.0, 0.0, 0.0, False
    d = (d0 / length, d1 / length, d2 / length)
    hit = surface
    reach = length
    stopped = True
    if max_range > 0.0 and length > max_range:
        hit = stopped = False
        reach = max_range
    free_len = reach - a.free_margin if stopped else reach
    t0, t1 = 0.0, reach
    if a.bounded:
        t0, t1 = _clip(origin, d, reach, a.lo, a.hi)
        hit = hit and _in(e, a.lo_idx, a.hi_idx)
    return e, d, t0, t1, free_len, hit


@numba.njit(cache=True, nogil=True)
def ray_segment(origin, end, a, buf, surface=True):
    """Voxels of one measurement ray (``a``: its :class:`RayArgs`; ``surface``: whether it ends on
    one, see :func:`_ray_setup`): writes the free ones to ``buf``.

    Returns ``(n_free, hit, end_index)``: the number of free voxels written,
    whether the ray ends in a voxel of the grid (a hit), and that voxel's index.
    """
    e, d, t0, t1, free_len, hit = _ray_setup(origin, end, a, surface)
    eps = a.eps
    n_free = 0
    if t1 > t0:
        cap = int((t1 - t0) / eps * 1.7321) + 4
        if buf.shape[0] < cap:
            return -cap, hit, e          # caller grows the buffer and retries
        n, n_walk = _walk(origin, d, t0, t1, eps, free_len, buf)
        for j in range(n_walk):          # drop the few boundary voxels the clip tolerance lets in
            x, y, z = buf[j, 0], buf[j, 1], buf[j, 2]
            # and the end voxel, which a ray ending on its far face leaves at the end
            if (not a.bounded or _in((x, y, z), a.lo_idx, a.hi_idx)) and not (x == e[0] and y == e[1] and z == e[2]):
                buf[n_free, 0] = x
                buf[n_free, 1] = y
                buf[n_free, 2] = z
                n_free += 1
    return n_free, hit, e


@numba.njit(cache=True, nogil=True)
def traced_ray(origin, end, a, buf, surface=True):
    """:func:`ray_segment`, first growing ``buf`` if the ray needs more room: ``(buf, n_free, hit, end_index)``."""
    n_free, hit, e = ray_segment(origin, end, a, buf, surface)
    if n_free < 0:
        buf = np.empty((-n_free, 3), dtype=np.int64)
        n_free, hit, e = ray_segment(origin, end, a, buf, surface)
    return buf, n_free, hit, e


@numba.njit(cache=True, nogil=True)
def _scan(origin, ends, surfaces, a, capacity, cap):
    """Count every voxel's observations in one scan (hits where rays end, free where they cross,
    at most ``cap`` of each) in a hash set; returns the set's keys and counts, unordered."""
    keys = np.full(capacity, _EMPTY, dtype=np.int64)
    counts = np.zeros((capacity, 2), dtype=np.uint8)
    count = 0
    buf = np.empty((256, 3), dtype=np.int64)
    for r in range(ends.shape[0]):
        buf, n_free, hit, e = traced_ray(origin, ends[r], a, buf, surfaces[r])
        if 2 * (count + n_free + 1) > len(keys):
            while 2 * (count + n_free + 1) > len(keys):
                keys, counts = _grow(keys, counts)
        for j in range(n_free):
            count += _set_count(keys, counts, key_of(buf[j, 0], buf[j, 1], buf[j, 2]), _FREE_COL, cap)
        if hit:
            count += _set_count(keys, counts, key_of(e[0], e[1], e[2]), _HIT_COL, cap)
    out_k = np.empty(count, dtype=np.int64)
    j = 0
    for i in range(len(keys)):
        if keys[i] != _EMPTY:
            out_k[j] = keys[i]
            j += 1
    return out_k, keys, counts


@numba.njit(cache=True, inline="always")
def _in(idx, lo_idx, hi_idx):
    for a in range(3):
        if idx[a] < lo_idx[a] or idx[a] >= hi_idx[a]:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def _scan_dense(origin, ends, surfaces, a, box_lo, box_hi, cap, hit_wins):
    """As :func:`_scan`, with counts kept in a dense array over the index box [box_lo, box_hi).

    The box holds every voxel the scan can touch; its flat C-order indices sort
    like keys, so the result needs neither hashing nor sorting. Returns sorted
    keys and their count pairs, hit-wins applied if asked.
    """
    ny = box_hi[1] - box_lo[1]
    nz = box_hi[2] - box_lo[2]
    dense = np.zeros(((box_hi[0] - box_lo[0]) * ny * nz, 2), dtype=np.uint8)
    no_buf = np.empty((0, 3), dtype=np.int64)
    for r in range(ends.shape[0]):
        e, d, t0, t1, free_len, hit = _ray_setup(origin, ends[r], a, surfaces[r])
        if t1 > t0:      # the box lies within the bounds, so its test drops what the clip tolerance lets in
            _walk(origin, d, t0, t1, a.eps, free_len, no_buf, dense, box_lo, box_hi, cap, e)
        if hit and _in(e, box_lo, box_hi):
            f = ((e[0] - box_lo[0]) * ny + e[1] - box_lo[1]) * nz + e[2] - box_lo[2]
            if dense[f, _HIT_COL] < cap:
                dense[f, _HIT_COL] += 1
    n = 0
    for f in range(dense.shape[0]):
        if dense[f, 0] | dense[f, 1]:
            n += 1
    keys = np.empty(n, dtype=np.int64)
    counts = np.empty((n, 2), dtype=np.uint8)
    j = 0
    for f in range(dense.shape[0]):
        h, c = dense[f, _HIT_COL], dense[f, _FREE_COL]
        if h | c:
            keys[j] = key_of(f // (ny * nz) + box_lo[0], (f // nz) % ny + box_lo[1], f % nz + box_lo[2])
            counts[j, _HIT_COL] = h
            counts[j, _FREE_COL] = 0 if hit_wins and h > 0 else c
            j += 1
    return keys, counts


DENSE_SCAN_LIMIT = 1 << 27
"""Scans whose bounding box holds at most this many voxels are counted in a dense array
(2 bytes a voxel); larger ones go through a hash set."""


def ray_args(grid: VoxelGrid, max_range: float | None = None, free_margin: float = 0.0) -> RayArgs:
    """The :class:`RayArgs` of rays into ``grid``, truncated at ``max_range`` (m, None: no limit)."""
    eps = float(grid.voxel_size)
    mr = 0.0 if max_range is None else float(max_range)
    if grid.bounds is None:
        return RayArgs(eps, (0.0,) * 3, (0.0,) * 3, False, (0,) * 3, (0,) * 3, mr, float(free_margin))
    lo, hi = grid.lo_index.astype(np.int64), grid.hi_index.astype(np.int64)
    return RayArgs(eps, tuple((lo * eps).tolist()), tuple((hi * eps).tolist()), True,
                   tuple(lo.tolist()), tuple(hi.tolist()), mr, float(free_margin))


def scan_voxels(grid: VoxelGrid, origin: np.ndarray, points: np.ndarray,
                max_range: float | None = None, free_margin: float = 0.0, max_rays: int = 1,
                hit_wins: bool = True, cut: np.ndarray | None = None):
    """The voxels one scan touches and its observations of each: sorted keys and count pairs.

    Every ray adds one free count to each voxel it crosses and one hit count to
    the voxel it ends in, at most ``max_rays`` of each class per voxel; with
    ``hit_wins`` a voxel with a hit keeps no free count. ``max_rays=1,
    hit_wins=True`` is one observation per voxel per scan, hit winning (the
    per-scan rule); see :mod:`entromap.sensor_model`.

    Parameters
    ----------
    grid : VoxelGrid
        Voxel size and optional bounds (rays are clipped to them).
    origin : (3,) float
        Sensor position x_k.
    points : (N, 3) float
        End points of the rays.
    max_range : float or None
        Rays longer than this are truncated there and carry no hit.
    free_margin : float
        Length in front of each end point that receives no free evidence (m).
    max_rays : int
        Most counts of one class a voxel gets from this scan, in [1, 255].
    hit_wins : bool
        Drop the free count of voxels that also have a hit.
    cut : (N,) bool or None
        Rays cut short at something not to be mapped (a teammate's body): free
        evidence up to the margin before their end points, and no hit.

    Returns
    -------
    keys : (K,) int64, sorted
    counts : (K, 2) uint8
        ``(n_hit, n_free)`` of each voxel in this scan.
    """
    a = ray_args(grid, max_range, free_margin)
    # one layout and type for every caller: one compiled kernel each
    origin, points = (np.ascontiguousarray(x, dtype=np.float64) for x in (origin, points))
    empty = np.empty(0, dtype=np.int64), np.empty((0, 2), dtype=np.uint8)
    if len(points) == 0:
        return empty
    box_lo, box_hi = _scan_box(grid, origin, points, a.max_range)
    if np.any(box_hi <= box_lo):
        return empty
    cap, hit_wins = np.uint8(max_rays), bool(hit_wins)
    surfaces = np.ones(len(points), dtype=np.bool_) if cut is None else ~np.asarray(cut, dtype=np.bool_)
    if np.prod((box_hi - box_lo).astype(np.float64)) <= DENSE_SCAN_LIMIT:
        return _scan_dense(origin, points, surfaces, a, box_lo, box_hi, cap, hit_wins)
    capacity = _initial_capacity(grid, origin, points, a.max_range)
    keys, set_keys, set_counts = _scan(origin, points, surfaces, a, capacity, cap)
    # np.sort of bare int64 is several times faster than an argsort: sort the keys,
    # then look their counts up in the set.
    keys = np.sort(keys)
    return keys, _set_lookup(set_keys, set_counts, keys, hit_wins)


@numba.njit(cache=True, nogil=True)
def _hull(points, origin):
    """Axis-aligned bounds of the points and the origin (numpy's axis-0 min over (N, 3) is slower)."""
    lo = origin.copy()
    hi = origin.copy()
    for i in range(points.shape[0]):
        for a in range(3):
            lo[a] = min(lo[a], points[i, a])
            hi[a] = max(hi[a], points[i, a])
    return lo, hi


def _scan_box(grid, origin, points, max_range):
    """Index box [lo, hi) holding every voxel of the scan: the rays' hull, within max range and bounds."""
    lo, hi = _hull(points, origin)
    if max_range > 0:
        lo = np.maximum(lo, origin - max_range)
        hi = np.minimum(hi, origin + max_range)
    box_lo = np.floor(lo / grid.voxel_size).astype(np.int64) - 1
    box_hi = np.floor(hi / grid.voxel_size).astype(np.int64) + 2
    if grid.bounds is not None:
        box_lo = np.maximum(box_lo, grid.lo_index)
        box_hi = np.minimum(box_hi, grid.hi_index)
    return box_lo, box_hi


def _initial_capacity(grid, origin, points, max_range) -> int:
    """A power of two near twice the voxel visits of the scan, so the set rarely regrows."""
    lengths = np.linalg.norm(points - origin, axis=1)
    if max_range > 0:
        lengths = np.minimum(lengths, max_range)
    visits = float(lengths.sum()) / grid.voxel_size * 1.5 + len(points)
    if grid.bounds is not None:
        visits = min(visits, 2.0 * grid.n_voxels)
    return 1 << int(np.clip(np.ceil(np.log2(2 * visits + 1)), 10, 27))


def ray_voxels(origin, end, voxel_size: float) -> np.ndarray:
    """Indices ``(K, 3)`` of the voxels a single segment crosses, in order (unbounded)."""
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(end, dtype=np.float64) - o
    length = float(np.linalg.norm(d))
    if length == 0.0:
        return np.floor(o / voxel_size).astype(np.int64)[None]
    buf = np.empty((int(length / voxel_size * 1.7321) + 4, 3), dtype=np.int64)
    # every argument given, typed as the scans' own call: numba's cache cannot key the array defaults,
    # so a call leaving them out would recompile in every process
    d = tuple((d / length).tolist())
    n, _ = _walk(o, d, 0.0, length, float(voxel_size), length, buf, _NO_DENSE, _NO_BOX, _NO_BOX, np.uint8(0),
                 (0, 0, 0))
    return buf[:n].copy()
