"""Lines of sight through a voxel grid, for a camera that may turn to any heading (compiled).

A point is in view of a sensor at s when it is within range and its elevation
seen from s lies inside the camera's vertical field (the platform turns in
place, so any azimuth can be faced), and the straight line to it crosses no
blocking voxel. Used to find where unobserved voxels can still be seen from
(:mod:`entromap.explore.frontier`) and, in the simulator, which free voxels a
team can observe at all.

The blocking voxels are given by their chessboard distance field
(:func:`blocking_distance`, 0 on them): a line is sampled every third of a
voxel, from its far end back, and from a sample d voxels from anything
blocking, the samples that cannot reach it are skipped, which gives the same
answer at a fraction of the look-ups.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy import ndimage

from entromap.cores import deal


@numba.njit(cache=True)
def in_view(dx, dy, dz, max_range, tan_low, tan_high) -> bool:
    """Whether the offset (dx, dy, dz) from the sensor is within range and the vertical field."""
    horiz = math.sqrt(dx * dx + dy * dy)
    return horiz * horiz + dz * dz <= max_range * max_range and tan_low * horiz <= dz <= tan_high * horiz


def blocking_distance(blocked: np.ndarray) -> np.ndarray:
    """The chessboard distance (in voxels, int64) of every voxel of the bool grid ``blocked`` to the
    nearest blocked one: 0 on them, the grid's extent where none is."""
    if not blocked.any():
        return np.full(blocked.shape, sum(blocked.shape), dtype=np.int64)
    return ndimage.distance_transform_cdt(~blocked, metric="chessboard").astype(np.int64)


@numba.njit(cache=True)
def line_clear(sx, sy, sz, px, py, pz, distance, origin, eps) -> bool:
    """Whether the segment from the sensor (sx, sy, sz) to the point crosses no blocking voxel
    (``distance``: a :func:`blocking_distance` field whose voxel [0, 0, 0] starts at ``origin``) before
    the point's own voxel."""
    nx, ny, nz = distance.shape
    ti = int(math.floor((px - origin[0]) / eps))
    tj = int(math.floor((py - origin[1]) / eps))
    tk = int(math.floor((pz - origin[2]) / eps))
    dx, dy, dz = px - sx, py - sy, pz - sz
    n = int(math.sqrt(dx * dx + dy * dy + dz * dz) / (eps / 3.0))
    per_sample = max(abs(dx), max(abs(dy), abs(dz))) / (max(n, 1) * eps)   # voxels a sample moves, at most
    m = n - 1                   # from the point back: what blocks a line mostly lies near its far end
    while m >= 1:
        t = m / n
        a = int(math.floor((sx + t * dx - origin[0]) / eps))
        b = int(math.floor((sy + t * dy - origin[1]) / eps))
        c = int(math.floor((sz + t * dz - origin[2]) / eps))
        step = 1
        if 0 <= a < nx and 0 <= b < ny and 0 <= c < nz:
            d = distance[a, b, c]
            if d == 0 and not (a == ti and b == tj and c == tk):
                return False
            # a sample j steps away lies within j·per_sample + 1 voxels (rounding to voxels) of this
            # one, so it is clear while that stays under d; half a voxel of margin for the arithmetic
            step = max(1, 1 + int((d - 1.5) / per_sample))
        m -= step
    return True


def visible_counts(spots, targets, weights, distance, origin, eps, max_range, tan_low, tan_high, cap, least):
    """How many of the ``targets`` (T, 3) each sensor spot (S, 3) has in view with a clear line, up to
    ``cap``, and the largest of their ``weights`` ((T,), in descending order): two (S,) arrays.

    A spot whose largest weight in view is at most ``least`` (S,) counts nothing: the caller needs
    neither. Both bounds end a spot's search early, which is where the time goes."""
    counts = np.zeros(len(spots), dtype=np.int64)
    best = np.zeros(len(spots))
    deal(_visible_counts, spots, targets, weights, distance, origin, eps, max_range, tan_low, tan_high, cap, least,
         counts, best)
    return counts, best


@numba.njit(cache=True, nogil=True)
def _visible_counts(spots, targets, weights, distance, origin, eps, max_range, tan_low, tan_high, cap, least,
                    counts, best, first, step):
    """:func:`visible_counts` of the spots first, first + step, ... (:func:`entromap.cores.deal`)."""
    for s in range(first, spots.shape[0], step):
        n = 0
        for t in range(targets.shape[0]):
            if n == 0 and weights[t] <= least[s]:
                break
            if sees(spots[s], targets[t], distance, origin, eps, max_range, tan_low, tan_high):
                if n == 0:
                    best[s] = weights[t]
                n += 1
                if n >= cap:
                    break
        counts[s] = n


@numba.njit(cache=True)
def sees(spot, target, distance, origin, eps, max_range, tan_low, tan_high) -> bool:
    """Whether a sensor at ``spot`` (3,) has ``target`` (3,) in view with a clear line of sight
    through the :func:`blocking_distance` field ``distance``."""
    return in_view(target[0] - spot[0], target[1] - spot[1], target[2] - spot[2], max_range, tan_low, tan_high) \
        and line_clear(spot[0], spot[1], spot[2], target[0], target[1], target[2], distance, origin, eps)
