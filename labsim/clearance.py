"""Floor clearance: a 2-D raster of the distance from each floor cell to the nearest obstacle in a
height band, the swept-circle collision test of a round robot driving on the floor."""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage


class ClearanceMap:
    """Distance (m) from points of the floor plane to the nearest obstacle in a height band.

    A round robot of radius r standing at (x, y) touches nothing when
    ``clearance(x, y) >= r``; checking the samples of a straight path is the
    swept-circle test. Everything outside the ``bounds``' xy rectangle counts
    as obstacle, so robots stay in the mapped volume.

    Parameters
    ----------
    solids : iterable of Solid
    bounds : (2, 3) array
        The mapped volume; its xy rectangle is the drivable area.
    z_range : (float, float)
        Height band (m) that the robot's body occupies; solids wholly above or
        below it (a table top over the robot) are not obstacles.
    resolution_m : float
        Raster cell edge. Distances are exact to about half a cell; a solid
        thinner than a cell may fall between cell centres and be missed (the
        robot's final PyBullet contact check catches those). Clearances beyond
        :data:`MAX_CLEARANCE_M` read as that.
    """

    def __init__(self, solids, bounds, z_range, resolution_m: float = 0.01):
        bounds = np.asarray(bounds, dtype=np.float64)
        z0, z1 = float(z_range[0]), float(z_range[1])
        if not resolution_m > 0 or not z1 > z0:
            raise ValueError("ClearanceMap needs resolution_m > 0 and z_range (z0, z1) with z1 > z0")
        self.resolution_m = res = float(resolution_m)
        margin = 2 * res
        self.origin = bounds[0, :2] - margin
        n = np.ceil((bounds[1, :2] - bounds[0, :2] + 2 * margin) / res).astype(int)
        xs = self.origin[0] + (np.arange(n[0]) + 0.5) * res
        ys = self.origin[1] + (np.arange(n[1]) + 0.5) * res
        zs = np.linspace(z0, z1, max(2, math.ceil((z1 - z0) / res) + 1))
        blocked = ~((xs[:, None] > bounds[0, 0]) & (xs[:, None] < bounds[1, 0])
                    & (ys[None, :] > bounds[0, 1]) & (ys[None, :] < bounds[1, 1]))
        for solid in solids:
            box = solid.aabb()
            if box[1, 2] < z0 or box[0, 2] > z1:
                continue
            ix = slice(np.searchsorted(xs, box[0, 0]), np.searchsorted(xs, box[1, 0], side="right"))
            iy = slice(np.searchsorted(ys, box[0, 1]), np.searchsorted(ys, box[1, 1], side="right"))
            if ix.start >= ix.stop or iy.start >= iy.stop:
                continue
            zz = zs[(zs >= box[0, 2]) & (zs <= box[1, 2])]
            if zz.size == 0:    # thinner than the z sampling: test it at its mid-height
                zz = np.array([np.clip((box[0, 2] + box[1, 2]) / 2, z0, z1)])
            blocked[ix, iy] |= solid.contains_grid(xs[ix], ys[iy], zz).any(axis=2)
        self.distance = _clearance_raster(blocked, res)

    def clearance(self, xy) -> np.ndarray:
        """Clearance ``(N,)`` in metres at floor points ``(N, 2)``, bilinear between cell centres; 0 outside."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        g = (xy - self.origin) / self.resolution_m - 0.5          # continuous cell-centre coordinates
        i0 = np.floor(g).astype(np.int64)
        f = g - i0
        n = np.array(self.distance.shape)
        ok = np.all((i0 >= 0) & (i0 + 1 < n), axis=1)
        out = np.zeros(len(xy))
        i, j, fx, fy = i0[ok, 0], i0[ok, 1], f[ok, 0], f[ok, 1]
        d = self.distance
        out[ok] = ((1 - fx) * (1 - fy) * d[i, j] + fx * (1 - fy) * d[i + 1, j]
                   + (1 - fx) * fy * d[i, j + 1] + fx * fy * d[i + 1, j + 1])
        return out


MAX_CLEARANCE_M = 2.0
"""Clearances are exact up to this distance and read this beyond it, m: what drives by the clearance
needs it near obstacles only, and the cap lets the raster's distances be computed a band at a time."""

ROWS_AT_ONCE = 1024
"""Raster rows whose distances are computed at once, from the feature transform of these rows and of
the rows within :data:`MAX_CLEARANCE_M` on either side."""


def _clearance_raster(blocked: np.ndarray, res: float, cap_m: float = MAX_CLEARANCE_M) -> np.ndarray:
    """The distance (float32, m) from each cell centre to the nearest blocked one, capped at ``cap_m``,
    less half a cell (the obstacle's edge lies somewhere between the last free and the first blocked
    centre): ``scipy.ndimage.distance_transform_edt(~blocked, sampling=res)``'s arithmetic, a band of
    rows at a time. The nearest blocked cell within ``cap_m`` of a row lies within the band widened by
    ``cap_m``, so the memory is that of a band, not of five raster-sized float64 arrays."""
    out = np.empty(blocked.shape, dtype=np.float32)
    halo = int(math.ceil(cap_m / res)) + 1
    cols = np.arange(blocked.shape[1])
    for r0 in range(0, blocked.shape[0], ROWS_AT_ONCE):
        r1 = min(blocked.shape[0], r0 + ROWS_AT_ONCE)
        a0, a1 = max(0, r0 - halo), min(blocked.shape[0], r1 + halo)
        ft = ndimage.distance_transform_edt(~blocked[a0:a1], sampling=res, return_distances=False,
                                            return_indices=True)[:, r0 - a0:r1 - a0]
        dx = (ft[0] - np.arange(r0 - a0, r1 - a0, dtype=ft.dtype)[:, None]).astype(np.float64) * res
        dy = (ft[1] - cols.astype(ft.dtype)[None, :]).astype(np.float64) * res
        out[r0:r1] = np.maximum(np.minimum(np.sqrt(dx * dx + dy * dy), cap_m) - res / 2, 0.0)
    return out
