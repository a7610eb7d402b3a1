"""Ground truth from a world's geometry: the coverage of every voxel of the mapped volume.

:class:`GroundTruth` holds the **coverage** of every voxel — the share of its
volume that obstacles cover, the quantity the paper's map estimates (§III:
"the portion of the cell which is covered") — found by sampling each voxel on
a regular sub-grid of ``s³`` points against the world's solids.

The solids (:mod:`labsim.solids`, those of URDF files from :mod:`labsim.urdf`),
their transforms (:mod:`labsim.transforms`) and the floor clearance raster
(:mod:`labsim.clearance`) have modules of their own; their names are still
importable from here.
"""
from __future__ import annotations

import math

import numpy as np

from entromap.geometry import VoxelGrid
from entromap.validate import number, positive
from labsim.clearance import ClearanceMap  # noqa: F401  (re-exported: its old home)
from labsim.solids import SHAPES, Solid  # noqa: F401  (re-exported)
from labsim.transforms import rpy_matrix, transform  # noqa: F401  (re-exported)
from labsim.urdf import urdf_solids  # noqa: F401  (re-exported)

MAX_SAMPLE_SPACING_M = 0.0125
"""Coverage is sampled at least this finely (m); a voxel gets ceil(eps / spacing)³ samples."""


class GroundTruth:
    """Coverage of every voxel of the mapped volume.

    Attributes
    ----------
    grid : VoxelGrid
        The grid, indexed exactly like ``entromap.geometry.VoxelGrid(voxel_size, bounds)``.
    coverage : float64 array of ``grid.shape``
        Share of each voxel's volume covered by obstacles, in [0, 1]
        (``grid.lo_index`` is element ``[0, 0, 0]``).
    occupied : bool array
        ``coverage >= occupied_share``: at least that share of the voxel is covered.
    free : bool array
        ``coverage == 0``: no sample of the voxel is covered. Voxels that are
        partly but less than ``occupied_share`` covered are neither.
    occupied_volume_m3 : float
        Obstacle volume in the voxels, ``coverage.sum() * voxel_size**3``.
    """

    def __init__(self, grid: VoxelGrid, coverage: np.ndarray, occupied_share: float = 0.5):
        number("occupied_share", occupied_share, 0.0, 1.0, lo_open=True)
        if coverage.shape != grid.shape:
            raise ValueError(f"coverage shape {coverage.shape} does not match the grid {grid.shape}")
        self.grid = grid
        self.coverage = coverage
        self.occupied_share = float(occupied_share)
        self.occupied = coverage >= occupied_share
        self.free = coverage == 0.0
        self.occupied_volume_m3 = float(coverage.sum() * grid.voxel_size ** 3)

    @property
    def voxel_size(self) -> float:
        return self.grid.voxel_size

    def occupied_centres(self) -> np.ndarray:
        """Centres ``(K, 3)`` of the occupied voxels, in metres."""
        return self.grid.centre(np.argwhere(self.occupied) + self.grid.lo_index)

    def coverage_at(self, points) -> np.ndarray:
        """Coverage ``(N,)`` of the voxels holding the points; NaN outside the grid."""
        idx = self.grid.index(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        out = np.full(len(idx), np.nan)
        inside = self.grid.inside(idx)
        local = idx[inside] - self.grid.lo_index
        out[inside] = self.coverage[local[:, 0], local[:, 1], local[:, 2]]
        return out


def compute_ground_truth(solids, bounds, voxel_size: float, occupied_share: float = 0.5,
                         max_spacing_m: float = MAX_SAMPLE_SPACING_M) -> GroundTruth:
    """Sample the union of ``solids`` over the voxels of ``VoxelGrid(voxel_size, bounds)``.

    Each voxel is split into ``s³`` equal cells, ``s = ceil(voxel_size / max_spacing_m)``,
    and its coverage is the share of cell centres inside any solid. The error of
    an obstacle's volume is of the order of its surface area times the spacing,
    and averages out over many voxels.
    """
    grid = VoxelGrid(voxel_size, bounds)
    positive("max_spacing_m", max_spacing_m)
    s = max(1, math.ceil(voxel_size / max_spacing_m - 1e-9))
    h = voxel_size / s
    origin = grid.lo_index * voxel_size
    n_fine = np.array(grid.shape) * s
    axes = [origin[a] + (np.arange(n_fine[a]) + 0.5) * h for a in range(3)]
    covered = np.zeros(tuple(n_fine), dtype=bool)
    for solid in solids:
        box = solid.aabb()
        lo = [np.searchsorted(axes[a], box[0, a], side="left") for a in range(3)]
        hi = [np.searchsorted(axes[a], box[1, a], side="right") for a in range(3)]
        if any(h_ <= l_ for l_, h_ in zip(lo, hi)):
            continue
        sub = np.stack(np.meshgrid(*(axes[a][lo[a]:hi[a]] for a in range(3)), indexing="ij"), axis=-1)
        inside = solid.contains(sub.reshape(-1, 3)).reshape(sub.shape[:3])
        covered[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] |= inside
    shape = grid.shape
    coverage = covered.reshape(shape[0], s, shape[1], s, shape[2], s).mean(axis=(1, 3, 5))
    return GroundTruth(grid, coverage, occupied_share)
