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

import numba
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
    coverage = box_coverage(solids, grid.lo_index, grid.hi_index, voxel_size, max_spacing_m)
    return GroundTruth(grid, coverage, occupied_share)


def grown_coverage(truth: GroundTruth, solids, lo_index, hi_index) -> np.ndarray:
    """The coverage over an index box holding the truth's own: the truth's coverage inside, and the
    shell around it sampled from ``solids`` (:func:`box_coverage`) in six slabs, so only the shell is new."""
    lo, hi = np.asarray(lo_index, dtype=np.int64), np.asarray(hi_index, dtype=np.int64)
    inner_lo, inner_hi = truth.grid.lo_index, truth.grid.hi_index
    if np.any(lo > inner_lo) or np.any(hi < inner_hi):
        raise ValueError(f"the box {lo.tolist()}..{hi.tolist()} must hold the truth's {inner_lo.tolist()}.."
                         f"{inner_hi.tolist()}")
    out = np.zeros(tuple(hi - lo))
    out[tuple(slice(a, b) for a, b in zip(inner_lo - lo, inner_hi - lo))] = truth.coverage
    for axis in range(3):          # a slab below and one above the truth's box, across what the axes before left
        for below in (True, False):
            s_lo, s_hi = lo.copy(), hi.copy()
            s_lo[:axis], s_hi[:axis] = inner_lo[:axis], inner_hi[:axis]
            if below:
                s_hi[axis] = inner_lo[axis]
            else:
                s_lo[axis] = inner_hi[axis]
            if np.all(s_hi > s_lo):
                out[tuple(slice(a, b) for a, b in zip(s_lo - lo, s_hi - lo))] = box_coverage(
                    solids, s_lo, s_hi, truth.grid.voxel_size)
    return out


def box_coverage(solids, lo_index, hi_index, voxel_size: float,
                 max_spacing_m: float = MAX_SAMPLE_SPACING_M) -> np.ndarray:
    """The coverage (float64, ``hi_index - lo_index``) of the voxels of an index box (see
    :func:`compute_ground_truth`).

    The box is sampled a slab of voxel layers along x at a time, so the memory it needs beyond
    its result is bounded (:data:`SLAB_SAMPLES` samples), whatever the volume.
    """
    s = max(1, math.ceil(voxel_size / max_spacing_m - 1e-9))
    h = voxel_size / s
    lo_index = np.asarray(lo_index, dtype=np.int64)
    shape = tuple(int(n) for n in np.asarray(hi_index) - lo_index)
    origin = lo_index * voxel_size
    n_fine = np.array(shape) * s
    axes = [origin[a] + (np.arange(n_fine[a]) + 0.5) * h for a in range(3)]
    boxes = []
    for solid in solids:
        box = solid.aabb()
        lo = [int(np.searchsorted(axes[a], box[0, a], side="left")) for a in range(3)]
        hi = [int(np.searchsorted(axes[a], box[1, a], side="right")) for a in range(3)]
        if all(h_ > l_ for l_, h_ in zip(lo, hi)):
            boxes.append((solid, lo, hi))
    coverage = np.zeros(shape)
    layers = max(1, SLAB_SAMPLES // max(1, shape[1] * shape[2] * s ** 3))
    for x0 in range(0, shape[0], layers):
        x1 = min(shape[0], x0 + layers)
        f0, f1 = x0 * s, x1 * s
        covered = np.zeros(((x1 - x0) * s, n_fine[1], n_fine[2]), dtype=bool)
        touched = np.zeros((x1 - x0, shape[1], shape[2]), dtype=bool)
        for solid, lo, hi in boxes:
            a0, a1 = max(lo[0], f0), min(hi[0], f1)
            if a1 <= a0:
                continue
            rows = max(1, SOLID_SAMPLES // ((a1 - a0) * (hi[2] - lo[2])))
            for b0 in range(lo[1], hi[1], rows):
                b1 = min(hi[1], b0 + rows)
                covered[a0 - f0:a1 - f0, b0:b1, lo[2]:hi[2]] |= solid.contains_grid(
                    axes[0][a0:a1], axes[1][b0:b1], axes[2][lo[2]:hi[2]])
            touched[(a0 - f0) // s:(a1 - f0 - 1) // s + 1, lo[1] // s:(hi[1] - 1) // s + 1,
                    lo[2] // s:(hi[2] - 1) // s + 1] = True
        _count_samples(covered, touched, s, coverage[x0:x1])
    return coverage


@numba.njit(cache=True)
def _count_samples(covered, touched, s, out):
    """The share of covered samples of each touched voxel (an integer count over s³, which equals
    the mean of the bools exactly), into ``out``."""
    n = float(s ** 3)
    ii, jj, kk = np.nonzero(touched)
    for m in range(len(ii)):
        i, j, k = ii[m], jj[m], kk[m]
        c = 0
        for a in range(i * s, (i + 1) * s):
            for b in range(j * s, (j + 1) * s):
                for d in range(k * s, (k + 1) * s):
                    c += covered[a, b, d]
        out[i, j, k] = c / n


SLAB_SAMPLES = 1 << 25
"""Sub-voxel samples of one slab of :func:`box_coverage` (bools: 32 MB)."""
SOLID_SAMPLES = 1 << 20
"""Sub-voxel samples of one solid tested at once (their coordinates: 24 MB)."""
