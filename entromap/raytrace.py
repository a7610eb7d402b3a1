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

import numba
import numpy as np

from entromap.geometry import KEY_BITS, KEY_OFFSET, VoxelGrid
from entromap.sensor_model import FREE, HIT

_EMPTY = -1
_TIE = 1e-9   # relative tolerance (in voxels) under which boundary crossings count as simultaneous


@numba.njit(cache=True, inline="always")
def _key(ix, iy, iz):
    return ((ix + KEY_OFFSET) << (2 * KEY_BITS)) | ((iy + KEY_OFFSET) << KEY_BITS) | (iz + KEY_OFFSET)


@numba.njit(cache=True, inline="always")
def _slot(key, mask):
    # splitmix64's finaliser: every bit of the key (x sits in the top bits) reaches the slot
    z = np.uint64(key)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return np.int64(z ^ (z >> np.uint64(31))) & mask


@numba.njit(cache=True)
def _set_insert(keys, cls, key, c):
    """Insert into an open-addressing set; the larger class wins. Returns 1 if the key is new."""
    mask = len(keys) - 1
    i = _slot(key, mask)
    while True:
        k = keys[i]
        if k == key:
            if c > cls[i]:
                cls[i] = c
            return 0
        if k == _EMPTY:
            keys[i] = key
            cls[i] = c
            return 1
        i = (i + 1) & mask


@numba.njit(cache=True)
def _grow(keys, cls):
    new_keys = np.full(2 * len(keys), _EMPTY, dtype=np.int64)
    new_cls = np.zeros(2 * len(keys), dtype=np.uint8)
    for i in range(len(keys)):
        if keys[i] != _EMPTY:
            _set_insert(new_keys, new_cls, keys[i], cls[i])
    return new_keys, new_cls


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _walk(o, d, t0, t1, eps, free_len, out_idx):
    """DDA over [t0, t1] of the unit ray o + t·d; writes visited voxel indices.

    Returns the number of voxels written and how many of them the ray leaves
    before ``free_len`` (a prefix, since voxels are visited in order).
    """
    tm = t0 + 1e-12 * eps if t1 > t0 else t0
    ix = np.int64(np.floor((o[0] + tm * d[0]) / eps))
    iy = np.int64(np.floor((o[1] + tm * d[1]) / eps))
    iz = np.int64(np.floor((o[2] + tm * d[2]) / eps))
    sx, tx, dx = _axis_setup(o[0], d[0], ix, eps)
    sy, ty, dy = _axis_setup(o[1], d[1], iy, eps)
    sz, tz, dz = _axis_setup(o[2], d[2], iz, eps)
    n = 0
    n_free = 0
    tol = _TIE * eps
    while n < out_idx.shape[0]:
        out_idx[n, 0] = ix
        out_idx[n, 1] = iy
        out_idx[n, 2] = iz
        t_exit = min(tx, min(ty, tz))
        n += 1
        if t_exit <= free_len + tol:
            n_free = n
        if t_exit >= t1 - tol:
            break
        # every axis whose boundary the ray crosses at t_exit steps: edges and corners are crossed at once
        if tx <= t_exit + tol:
            ix += sx
            tx += dx
        if ty <= t_exit + tol:
            iy += sy
            ty += dy
        if tz <= t_exit + tol:
            iz += sz
            tz += dz
    return n, n_free


@numba.njit(cache=True)
def ray_segment(origin, end, eps, lo, hi, bounded, max_range, free_margin, lo_idx, hi_idx, buf):
    """Voxels of one measurement ray: writes the free ones to ``buf``.

    Returns ``(n_free, hit, end_index)``: the number of free voxels written,
    whether the ray ends in a voxel of the grid (a hit), and that voxel's index.
    """
    e = (np.int64(np.floor(end[0] / eps)), np.int64(np.floor(end[1] / eps)), np.int64(np.floor(end[2] / eps)))
    d0, d1, d2 = end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]
    length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if length == 0.0:
        return 0, False, e
    d = (d0 / length, d1 / length, d2 / length)
    hit = True
    reach = length
    if max_range > 0.0 and length > max_range:
        hit = False
        reach = max_range
    free_len = reach - free_margin if hit else reach
    t0, t1 = 0.0, reach
    if bounded:
        t0, t1 = _clip(origin, d, reach, lo, hi)
        hit = hit and _in(e, lo_idx, hi_idx)
    n_free = 0
    if t1 > t0:
        cap = int((t1 - t0) / eps * 1.7321) + 4
        if buf.shape[0] < cap:
            return -cap, hit, e          # caller grows the buffer and retries
        n, n_walk = _walk(origin, d, t0, t1, eps, free_len, buf)
        for j in range(n_walk):          # drop the few boundary voxels the clip tolerance lets in
            x, y, z = buf[j, 0], buf[j, 1], buf[j, 2]
            if not bounded or _in((x, y, z), lo_idx, hi_idx):
                buf[n_free, 0] = x
                buf[n_free, 1] = y
                buf[n_free, 2] = z
                n_free += 1
    return n_free, hit, e


@numba.njit(cache=True)
def traced_ray(origin, end, eps, lo, hi, bounded, max_range, free_margin, lo_idx, hi_idx, buf):
    """:func:`ray_segment`, first growing ``buf`` if the ray needs more room: ``(buf, n_free, hit, end_index)``."""
    n_free, hit, e = ray_segment(origin, end, eps, lo, hi, bounded, max_range, free_margin, lo_idx, hi_idx, buf)
    if n_free < 0:
        buf = np.empty((-n_free, 3), dtype=np.int64)
        n_free, hit, e = ray_segment(origin, end, eps, lo, hi, bounded, max_range, free_margin, lo_idx, hi_idx, buf)
    return buf, n_free, hit, e


@numba.njit(cache=True)
def _scan(origin, ends, eps, lo, hi, bounded, max_range, free_margin, lo_idx, hi_idx, capacity):
    """Classify every voxel of one scan: FREE where crossed, HIT at the end, hit wins."""
    keys = np.full(capacity, _EMPTY, dtype=np.int64)
    cls = np.zeros(capacity, dtype=np.uint8)
    count = 0
    buf = np.empty((256, 3), dtype=np.int64)
    for r in range(ends.shape[0]):
        buf, n_free, hit, e = traced_ray(origin, ends[r], eps, lo, hi, bounded, max_range, free_margin,
                                         lo_idx, hi_idx, buf)
        if 2 * (count + n_free + 1) > len(keys):
            while 2 * (count + n_free + 1) > len(keys):
                keys, cls = _grow(keys, cls)
        for j in range(n_free):
            count += _set_insert(keys, cls, _key(buf[j, 0], buf[j, 1], buf[j, 2]), FREE)
        if hit:
            count += _set_insert(keys, cls, _key(e[0], e[1], e[2]), HIT)
    out_k = np.empty(count, dtype=np.int64)
    out_c = np.empty(count, dtype=np.uint8)
    j = 0
    for i in range(len(keys)):
        if keys[i] != _EMPTY:
            out_k[j] = keys[i]
            out_c[j] = cls[i]
            j += 1
    return out_k, out_c


@numba.njit(cache=True, inline="always")
def _in(idx, lo_idx, hi_idx):
    for a in range(3):
        if idx[a] < lo_idx[a] or idx[a] >= hi_idx[a]:
            return False
    return True


@numba.njit(cache=True)
def _scan_dense(origin, ends, eps, lo, hi, bounded, max_range, free_margin, lo_idx, hi_idx, box_lo, box_hi):
    """As :func:`_scan`, with classes marked in a dense array over the index box [box_lo, box_hi).

    The box holds every voxel the scan can touch; its flat C-order indices sort
    like keys, so the result needs neither hashing nor sorting.
    """
    ny = box_hi[1] - box_lo[1]
    nz = box_hi[2] - box_lo[2]
    dense = np.zeros((box_hi[0] - box_lo[0]) * ny * nz, dtype=np.uint8)
    buf = np.empty((256, 3), dtype=np.int64)
    for r in range(ends.shape[0]):
        buf, n_free, hit, e = traced_ray(origin, ends[r], eps, lo, hi, bounded, max_range, free_margin,
                                         lo_idx, hi_idx, buf)
        for j in range(n_free):
            x, y, z = buf[j, 0], buf[j, 1], buf[j, 2]
            if _in((x, y, z), box_lo, box_hi):
                f = ((x - box_lo[0]) * ny + y - box_lo[1]) * nz + z - box_lo[2]
                if dense[f] < FREE:
                    dense[f] = FREE
        if hit and _in(e, box_lo, box_hi):
            dense[((e[0] - box_lo[0]) * ny + e[1] - box_lo[1]) * nz + e[2] - box_lo[2]] = HIT
    flat = np.flatnonzero(dense)
    keys = np.empty(len(flat), dtype=np.int64)
    for j in range(len(flat)):
        f = flat[j]
        keys[j] = _key(f // (ny * nz) + box_lo[0], (f // nz) % ny + box_lo[1], f % nz + box_lo[2])
    return keys, dense[flat]


DENSE_SCAN_LIMIT = 1 << 28
"""Scans whose bounding box holds at most this many voxels are marked in a dense array
(1 byte a voxel); larger ones go through a hash set."""


def grid_args(grid: VoxelGrid):
    """The bounds of a grid in the form the compiled kernels take."""
    if grid.bounds is None:
        z = np.zeros(3)
        zi = np.zeros(3, dtype=np.int64)
        return z, z, False, zi, zi
    eps = grid.voxel_size
    return (grid.lo_index * eps, grid.hi_index * eps, True,
            grid.lo_index.astype(np.int64), grid.hi_index.astype(np.int64))


def scan_voxels(grid: VoxelGrid, origin: np.ndarray, points: np.ndarray,
                max_range: float | None = None, free_margin: float = 0.0):
    """The voxels one scan touches, once each: sorted keys and their class (FREE/HIT).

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
    """
    lo, hi, bounded, lo_idx, hi_idx = grid_args(grid)
    mr = 0.0 if max_range is None else float(max_range)
    if len(points) == 0:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.uint8)
    box_lo, box_hi = _scan_box(grid, origin, points, mr)
    if np.any(box_hi <= box_lo):
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.uint8)
    if np.prod((box_hi - box_lo).astype(np.float64)) <= DENSE_SCAN_LIMIT:
        return _scan_dense(origin, points, grid.voxel_size, lo, hi, bounded, mr, float(free_margin), lo_idx, hi_idx,
                           box_lo, box_hi)
    keys, cls = _scan(origin, points, grid.voxel_size, lo, hi, bounded, mr, float(free_margin), lo_idx, hi_idx,
                      _initial_capacity(grid, origin, points, mr))
    # np.sort of bare int64 is several times faster than an argsort: sort the keys,
    # then recover the few hit voxels by search among the sorted hit keys.
    hits = np.sort(keys[cls == HIT])
    keys = np.sort(keys)
    pos = np.minimum(np.searchsorted(hits, keys), max(len(hits) - 1, 0))
    is_hit = (hits[pos] == keys) if len(hits) else np.zeros(len(keys), dtype=bool)
    return keys, np.where(is_hit, HIT, FREE).astype(np.uint8)


def _scan_box(grid, origin, points, max_range):
    """Index box [lo, hi) holding every voxel of the scan: the rays' hull, within max range and bounds."""
    lo = np.minimum(points.min(axis=0), origin)
    hi = np.maximum(points.max(axis=0), origin)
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
    n, _ = _walk(o, d / length, 0.0, length, float(voxel_size), length, buf)
    return buf[:n].copy()
