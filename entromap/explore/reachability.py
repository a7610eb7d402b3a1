"""Reachability of a candidate viewpoint along the straight path to it (paper §V-C.4, eq. 30)."""
from __future__ import annotations

import numba
import numpy as np


def reachability(max_coverage, meets_teammate) -> np.ndarray:
    """ρ(x, l), eq. (30): min_{m ∈ O(Y, Y_l)} [1 − E(C_m)], or 0 when O(Y, Y_l) ∩ O_F\\i ≠ ∅.

    Parameters
    ----------
    max_coverage : (N,) array
        max_{m ∈ O(Y, Y_l)} E(C_m) over the voxels the body sweeps on each path.
    meets_teammate : (N,) bool array
        Whether the swept voxels meet a teammate's body.

    Returns
    -------
    (N,) float64 in [0, 1]
    """
    rho = 1.0 - np.asarray(max_coverage, dtype=np.float64)
    return np.where(np.asarray(meets_teammate, dtype=bool), 0.0, np.clip(rho, 0.0, 1.0))


def swept_maxima(coverage, team_bits, start, ends, top_layers, radius, low_layer):
    """Max E[C] and OR of teammate bits over the voxels O(Y, Y_l) a body sweeps on straight paths.

    The body is a vertical cylinder of ``radius`` whose xy follows the segment
    from ``start`` to each end; a column belongs when its centre lies within
    ``radius`` of the segment (its start and end columns always do), and its
    layers ``low_layer``..``top_layers[n]``. Columns outside the box count as
    fully covered: the box is the mapped volume and the body must stay in it.

    Parameters
    ----------
    coverage : (X, Y, Z) array
        E[C] over the box.
    team_bits : (X, Y, Z) integer array
        Bit j set where teammate j's body is.
    start : (2,) array
        Path start (x, y) in box voxel units (voxel i spans [i, i + 1)).
    ends : (N, 2) array
        Path ends, same units.
    top_layers : (N,) int array
        Highest layer (box index) of the body on each path.
    radius : float
        Body radius in voxels.
    low_layer : int
        Lowest layer (box index) that can obstruct the body.

    Returns
    -------
    max_coverage : (N,) float64
    bits : (N,) int64
    """
    coverage = np.ascontiguousarray(coverage, dtype=np.float64)
    team_bits = np.ascontiguousarray(team_bits, dtype=np.int64)
    cum_c, cum_b = _column_cumulatives(coverage, team_bits, int(low_layer))
    return _swept(cum_c, cum_b, np.asarray(start, dtype=np.float64),
                  np.ascontiguousarray(ends, dtype=np.float64).reshape(-1, 2),
                  np.clip(np.asarray(top_layers, dtype=np.int64).reshape(-1), 0, coverage.shape[2] - 1),
                  float(radius))


@numba.njit(cache=True)
def _column_cumulatives(coverage, bits, low):
    """Per column, running max of E[C] and OR of bits from layer ``low`` upwards."""
    nx, ny, nz = coverage.shape
    cum_c = np.zeros((nx, ny, nz))
    cum_b = np.zeros((nx, ny, nz), dtype=np.int64)
    for i in range(nx):
        for j in range(ny):
            c, b = 0.0, np.int64(0)
            for k in range(max(low, 0), nz):
                c = max(c, coverage[i, j, k])
                b |= bits[i, j, k]
                cum_c[i, j, k] = c
                cum_b[i, j, k] = b
    return cum_c, cum_b


@numba.njit(cache=True)
def _swept(cum_c, cum_b, start, ends, tops, radius):
    nx, ny, _ = cum_c.shape
    n = ends.shape[0]
    out_c = np.zeros(n)
    out_b = np.zeros(n, dtype=np.int64)
    r2 = radius * radius * (1 + 1e-9)
    ax, ay = start[0], start[1]
    for m in range(n):
        bx, by = ends[m, 0], ends[m, 1]
        k = tops[m]
        dx, dy = bx - ax, by - ay
        len2 = dx * dx + dy * dy
        i0 = int(np.floor(min(ax, bx) - radius))
        i1 = int(np.floor(max(ax, bx) + radius))
        j0 = int(np.floor(min(ay, by) - radius))
        j1 = int(np.floor(max(ay, by) + radius))
        c, b = 0.0, np.int64(0)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                px, py = i + 0.5 - ax, j + 0.5 - ay
                t = 0.0 if len2 == 0 else min(1.0, max(0.0, (px * dx + py * dy) / len2))
                ex, ey = px - t * dx, py - t * dy
                own = (i == int(np.floor(ax)) and j == int(np.floor(ay))) or \
                      (i == int(np.floor(bx)) and j == int(np.floor(by)))
                if ex * ex + ey * ey <= r2 or own:
                    if 0 <= i < nx and 0 <= j < ny:
                        c = max(c, cum_c[i, j, k])
                        b |= cum_b[i, j, k]
                    else:
                        c = 1.0
        out_c[m] = c
        out_b[m] = b
    return out_c, out_b
