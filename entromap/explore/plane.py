"""The sensor's motion plane Γ and the candidate neighbourhood N_Γ (paper §V-C.1, eqs. 22-24)."""
from __future__ import annotations

import numpy as np

from entromap.explore.params import PLANES
from entromap.geometry import as_point, as_points
from entromap.pose import Pose, heading, transverse
from entromap.validate import one_of


def plane_axes(pose: Pose, plane: str = "level") -> tuple[np.ndarray, np.ndarray]:
    """The unit axes (p̂, q̂) spanning Γ through the sensor at ``pose``.

    ``"level"`` takes the platform's axes on a level floor: eqs. (13) and (21)
    at the pose's yaw with zero pitch and roll. ``"sensor"`` takes the sensor's
    own p̂ (eq. 13) and q̂ (eq. 21).
    """
    one_of("plane", plane, PLANES)
    if plane == "level":
        return heading(pose.yaw, 0.0), transverse(pose.yaw, 0.0, 0.0)
    return pose.heading(), pose.transverse()


def project_on_plane(u, p, q) -> np.ndarray:
    """proj_Γ u = (u·p̂) p̂ + (u·q̂) q̂, eq. (22), for vectors ``u`` (N, 3)."""
    u = np.asarray(u, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    return np.outer(u @ p, p) + np.outer(u @ q, q)


def offset_to_voxels(position, centres) -> np.ndarray:
    """u(x, l) = w(l) − x, eq. (23): vectors (N, 3) from the robot's position to voxel centres."""
    return as_points(centres, "centres") - as_point(position, "position")


def neighbourhood(grid, position, r: float, p, q, lo=None, hi=None) -> np.ndarray:
    """N_Γ(x, r) = {l ∈ Y : ‖u(x, l)‖ ≤ r, l = v(proj_Γ w(l))}, eq. (24).

    Γ passes through x, so the projection of the point w(l) is
    x + proj_Γ u(x, l); the second condition keeps the voxels Γ cuts through
    their own projection — one layer of voxels around the plane.

    Parameters
    ----------
    grid : entromap.geometry.VoxelGrid
        The grid Y; voxels outside its bounds are left out.
    position : (3,) array
        Robot (sensor) position x, m.
    r : float
        Range, m.
    p, q : (3,) arrays
        Axes of Γ (:func:`plane_axes`).
    lo, hi : (3,) int arrays, optional
        Restrict to this index box (``hi`` exclusive).

    Returns
    -------
    (N, 3) int64
        Indices of the voxels of N_Γ, in C order of their box.
    """
    x = as_point(position, "position")
    box_lo = grid.index(x[None] - r)[0]
    box_hi = grid.index(x[None] + r)[0] + 1
    # Γ's points within r of x lie within r·|(p_z, q_z)| of its height (Cauchy-Schwarz): a layer when level
    reach_z = r * float(np.hypot(p[2], q[2]))
    box_lo[2] = max(box_lo[2], int(np.floor((x[2] - reach_z) / grid.voxel_size)) - 1)
    box_hi[2] = min(box_hi[2], int(np.floor((x[2] + reach_z) / grid.voxel_size)) + 2)
    if lo is not None:
        box_lo, box_hi = np.maximum(box_lo, lo), np.minimum(box_hi, hi)
    if grid.bounds is not None:     # the voxels outside are left out: never enumerate them
        box_lo, box_hi = np.maximum(box_lo, grid.lo_index), np.minimum(box_hi, grid.hi_index)
    if np.any(box_hi <= box_lo):
        return np.empty((0, 3), dtype=np.int64)
    # slab by slab along x (C order is x-major), so a whole-map neighbourhood needs bounded memory
    per_x = int(np.prod(box_hi[1:] - box_lo[1:]))
    layers = max(1, NEIGHBOURHOOD_SLAB // per_x)
    yz = [np.arange(a, b) for a, b in zip(box_lo[1:], box_hi[1:])]
    parts = [_on_plane(grid, x, r, p, q, [np.arange(a, min(a + layers, box_hi[0])), *yz])
             for a in range(int(box_lo[0]), int(box_hi[0]), layers)]
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


NEIGHBOURHOOD_SLAB = 1 << 20
"""Voxels of the box :func:`neighbourhood` tests at once."""


def _on_plane(grid, x, r, p, q, axes) -> np.ndarray:
    """The voxels of N_Γ(x, r) (eq. 24) among those of the index box with these axes, in C order."""
    idx = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    idx = idx[grid.inside(idx)]
    u = offset_to_voxels(x, grid.centre(idx))
    keep = np.linalg.norm(u, axis=1) <= r * (1 + 1e-9)
    idx, u = idx[keep], u[keep]
    on_plane = np.all(grid.index(x + project_on_plane(u, p, q)) == idx, axis=1)
    return idx[on_plane]
