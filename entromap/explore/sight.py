"""Lines of sight through a voxel grid, for a camera that may turn to any heading (compiled).

A point is in view of a sensor at s when it is within range and its elevation
seen from s lies inside the camera's vertical field (the platform turns in
place, so any azimuth can be faced), and the straight line to it crosses no
blocking voxel. Used to find where unobserved voxels can still be seen from
(:mod:`entromap.explore.frontier`) and, in the simulator, which free voxels a
team can observe at all.
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def in_view(dx, dy, dz, max_range, tan_low, tan_high) -> bool:
    """Whether the offset (dx, dy, dz) from the sensor is within range and the vertical field."""
    horiz = math.sqrt(dx * dx + dy * dy)
    return horiz * horiz + dz * dz <= max_range * max_range and tan_low * horiz <= dz <= tan_high * horiz


@numba.njit(cache=True)
def line_clear(sx, sy, sz, px, py, pz, blocked, origin, eps) -> bool:
    """Whether the segment from the sensor (sx, sy, sz) to the point crosses no ``blocked`` voxel
    (a dense bool grid whose voxel [0, 0, 0] starts at ``origin``) before the point's own voxel."""
    nx, ny, nz = blocked.shape
    ti = int(math.floor((px - origin[0]) / eps))
    tj = int(math.floor((py - origin[1]) / eps))
    tk = int(math.floor((pz - origin[2]) / eps))
    dx, dy, dz = px - sx, py - sy, pz - sz
    n = int(math.sqrt(dx * dx + dy * dy + dz * dz) / (eps / 3.0))
    for m in range(1, n):
        t = m / n
        a = int(math.floor((sx + t * dx - origin[0]) / eps))
        b = int(math.floor((sy + t * dy - origin[1]) / eps))
        c = int(math.floor((sz + t * dz - origin[2]) / eps))
        if 0 <= a < nx and 0 <= b < ny and 0 <= c < nz and blocked[a, b, c] and not (a == ti and b == tj and c == tk):
            return False
    return True


@numba.njit(cache=True)
def visible_counts(spots, targets, weights, blocked, origin, eps, max_range, tan_low, tan_high, cap, least):
    """How many of the ``targets`` (T, 3) each sensor spot (S, 3) has in view with a clear line, up to
    ``cap``, and the largest of their ``weights`` (T,, in descending order): two (S,) arrays.

    A spot whose largest weight in view is at most ``least`` (S,) counts nothing: the caller needs
    neither. Both bounds end a spot's search early, which is where the time goes."""
    counts = np.zeros(spots.shape[0], dtype=np.int64)
    best = np.zeros(spots.shape[0])
    for s in range(spots.shape[0]):
        n = 0
        for t in range(targets.shape[0]):
            if n == 0 and weights[t] <= least[s]:
                break
            if sees(spots[s], targets[t], blocked, origin, eps, max_range, tan_low, tan_high):
                if n == 0:
                    best[s] = weights[t]
                n += 1
                if n >= cap:
                    break
        counts[s] = n
    return counts, best


@numba.njit(cache=True)
def sees(spot, target, blocked, origin, eps, max_range, tan_low, tan_high) -> bool:
    """Whether a sensor at ``spot`` (3,) has ``target`` (3,) in view with a clear line of sight."""
    return in_view(target[0] - spot[0], target[1] - spot[1], target[2] - spot[2], max_range, tan_low, tan_high) \
        and line_clear(spot[0], spot[1], spot[2], target[0], target[1], target[2], blocked, origin, eps)
