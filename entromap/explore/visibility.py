"""The robot's visibility region and visible map (paper §V-A and §V-B, eqs. 12, 15, 17).

The estimate (r̂, α̂) of eq. (14) from a batch is
:func:`entromap.visibility_estimate.measured_visibility`; here r and α are given.
"""
from __future__ import annotations

import numpy as np

from entromap.geometry import as_point, as_points
from entromap.validate import number, positive

_TOL = 1e-9   # points exactly on the region's boundary belong to it despite rounding


def check_visibility(r, alpha, name: str = "") -> tuple[float, float]:
    """Validate visibility parameters: range ``r`` > 0 (m) and half-angle ``alpha`` in (0, π) (rad)."""
    prefix = f"{name}." if name else ""
    return positive(f"{prefix}r", r), number(f"{prefix}alpha", alpha, 0.0, np.pi, lo_open=True, hi_open=True)


def in_visibility_region(points, position, heading, r: float, alpha: float) -> np.ndarray:
    """Which points lie in V(x, a, r, α), eq. (12).

    V = {y : ‖y − x‖ ≤ r, arccos((y − x)·p̂ / ‖y − x‖) ≤ α}. The apex y = x,
    where the angle is undefined, is taken to belong (the region is closed).

    Parameters
    ----------
    points : (N, 3) array
        Points y, m.
    position : (3,) array
        Sensor position x, m.
    heading : (3,) array
        Unit heading p̂ of eq. (13).
    r, alpha : float
        Range (m) and half-angle (rad).

    Returns
    -------
    (N,) bool
    """
    y = as_points(points)
    x = as_point(position, "position")
    p = as_point(heading, "heading")
    r, alpha = check_visibility(r, alpha)
    d = y - x
    dist = np.linalg.norm(d, axis=1)
    # dot >= cos(alpha)·|d| is the arccos test without dividing by |d| = 0.
    in_angle = d @ p >= np.cos(alpha) * dist - _TOL * max(r, 1.0)
    return (dist <= r * (1 + _TOL)) & in_angle


def visible_voxels(grid, lo, hi, position, heading, r: float, alpha: float) -> np.ndarray:
    """Z_i = {l ∈ Y : w(l) ∈ V(x, a, r, α)}, eq. (15), over the index box [lo, hi).

    Parameters
    ----------
    grid : entromap.geometry.VoxelGrid
        The grid Y (only its voxel size is used; the caller clips the box to the bounds).
    lo, hi : (3,) int arrays
        The index box, ``hi`` exclusive.
    position, heading, r, alpha
        As for :func:`in_visibility_region`.

    Returns
    -------
    bool array of shape ``hi - lo``
        True for the voxels of Z_i.
    """
    lo = np.asarray(lo, dtype=np.int64)
    hi = np.asarray(hi, dtype=np.int64)
    x = as_point(position, "position")
    r, alpha = check_visibility(r, alpha)
    out = np.zeros(tuple(hi - lo), dtype=bool)
    # Only the box around the sphere of radius r can hold visible voxels.
    sub_lo = np.maximum(lo, grid.index(x[None] - r)[0])
    sub_hi = np.minimum(hi, grid.index(x[None] + r)[0] + 1)
    if np.any(sub_hi <= sub_lo):
        return out
    axes = [np.arange(a, b) for a, b in zip(sub_lo, sub_hi)]
    idx = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = in_visibility_region(grid.centre(idx), x, heading, r, alpha)
    sl = tuple(slice(a, b) for a, b in zip(sub_lo - lo, sub_hi - lo))
    out[sl] = inside.reshape(tuple(sub_hi - sub_lo))
    return out


def visible_entropy(entropy, visible) -> float:
    """H(C_i) = Σ_{l ∈ Z_i} H(C_l), eq. (17), in bits.

    Parameters
    ----------
    entropy : array
        Voxel entropies H(C_l), bits (dense, any shape).
    visible : bool array of the same shape
        Membership of Z_i.
    """
    entropy = np.asarray(entropy, dtype=np.float64)
    visible = np.asarray(visible, dtype=bool)
    if entropy.shape != visible.shape:
        raise ValueError(f"entropy {entropy.shape} and visible {visible.shape} must have the same shape")
    return float(entropy[visible].sum())
