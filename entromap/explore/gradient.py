"""The entropy gradient on the sensor's motion plane and the gaze on arrival (eqs. 25-28)."""
from __future__ import annotations

import numpy as np

from entromap.explore.params import ExploreParams
from entromap.explore.plane import neighbourhood, plane_axes, project_on_plane
from entromap.map import VoxelMap
from entromap.pose import Pose
from entromap.validate import check_instance, positive


def entropy_gradient(entropy, index, voxel_size: float) -> np.ndarray:
    """∇H(l) ≈ (1/ε)[H(l) − H(l_x−), H(l) − H(l_y−), H(l) − H(l_z−)]ᵀ, eq. (25), bits/m.

    Parameters
    ----------
    entropy : (X, Y, Z) array
        Voxel entropies over a box, bits.
    index : (N, 3) int array
        Voxels l, as indices into ``entropy``.
    voxel_size : float
        ε, m.

    Returns
    -------
    (N, 3) float64
        A component is 0 where l's lower neighbour lies outside the box: the box
        is the part of Y the caller has, so no neighbour there means no voxel.
    """
    entropy = np.asarray(entropy, dtype=np.float64)
    idx = np.asarray(index, dtype=np.int64)
    h = entropy[idx[:, 0], idx[:, 1], idx[:, 2]]
    grad = np.zeros((len(idx), 3))
    for axis in range(3):   # three axes, not a loop over voxels
        nb = idx.copy()
        nb[:, axis] -= 1
        ok = nb[:, axis] >= 0
        grad[ok, axis] = h[ok] - entropy[nb[ok, 0], nb[ok, 1], nb[ok, 2]]
    return grad / voxel_size


def plane_gradient(gradient, p, q) -> np.ndarray:
    """∇H_Γ(l) = proj_Γ ∇H(l), eq. (26)."""
    return project_on_plane(gradient, p, q)


def normalised_magnitude(plane_grad, voxel_size: float, bins: int) -> np.ndarray:
    """‖∇H_Γ(l)‖_N = ε / (√2 log2 b) · ‖∇H_Γ(l)‖, eq. (27), in [0, 1].

    The bound is exact on a level Γ (two components of at most log2 b / ε
    each); a tilted Γ can hold up to √3 of it, so the result is clipped to 1.
    """
    mag = np.linalg.norm(np.asarray(plane_grad, dtype=np.float64), axis=1)
    return np.clip(voxel_size / (np.sqrt(2.0) * np.log2(bins)) * mag, 0.0, 1.0)


def gaze_direction(plane_grad) -> np.ndarray:
    """p̂(l) = ∇H_Γ(l) / ‖∇H_Γ(l)‖, eq. (28); rows of zeros where ∇H_Γ(l) = 0 (undefined)."""
    g = np.asarray(plane_grad, dtype=np.float64)
    mag = np.linalg.norm(g, axis=1, keepdims=True)
    return np.divide(g, mag, out=np.zeros_like(g), where=mag > 0)


def gradient_field(m: VoxelMap, pose: Pose, params: ExploreParams | None = None,
                   radius: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The normalised gradient magnitude (eq. 27) over the voxels of Γ, as in the paper's Fig. 6.

    Parameters
    ----------
    m : entromap.VoxelMap
        The map.
    pose : Pose
        The sensor pose that places Γ.
    params : ExploreParams, optional
        Only ``plane`` is used.
    radius : float, optional
        Limit to voxels within this distance of the sensor, m. Required for an
        unbounded map; by default the whole bounded volume.

    Returns
    -------
    xy : (K, 2) float64
        x, y of the voxel centres, m.
    values : (K,) float64
        ‖∇H_Γ(l)‖_N in [0, 1].
    """
    check_instance("pose", pose, Pose)
    params = params or ExploreParams()
    grid = m.grid
    if radius is None:
        if grid.bounds is None:
            raise ValueError("radius is required for an unbounded map")
        corners = np.array(np.meshgrid(*grid.bounds.T, indexing="ij")).reshape(3, -1).T
        radius = float(np.linalg.norm(corners - pose.position, axis=1).max())
    else:
        positive("radius", radius)
    p, q = plane_axes(pose, params.plane)
    idx = neighbourhood(grid, pose.position, radius, p, q)
    if len(idx) == 0:
        return np.empty((0, 2)), np.empty(0)
    lo = idx.min(axis=0) - 1
    if grid.bounds is not None:
        lo = np.maximum(lo, grid.lo_index)
    hi = idx.max(axis=0) + 1
    entropy = m.dense_entropy(lo, hi)
    grad = plane_gradient(entropy_gradient(entropy, idx - lo, m.voxel_size), p, q)
    return grid.centre(idx)[:, :2], normalised_magnitude(grad, m.voxel_size, m.bins)
