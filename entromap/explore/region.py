"""The box of a robot's map a selection can touch, and the map's dense arrays over it.

The candidates lie within the search radius of the robot and see within r of themselves, so the
box has half-size search radius + r (clipped to the map's bounds). Each array is read from the map
once, on first use.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from entromap.explore.frozen import Frozen
from entromap.explore.profile import Profiler, timed
from entromap.geometry import unpack_keys


def grown_box(box, voxels: float) -> tuple[np.ndarray, np.ndarray]:
    """The index box ``box`` (``(lo, hi)``) grown by ``voxels`` (rounded up, and one more) on every side."""
    grow = int(np.ceil(voxels)) + 1
    return np.asarray(box[0]) - grow, np.asarray(box[1]) + grow


class Region(Frozen):
    """Dense arrays of map ``m`` over the box of half-size ``half`` (m) around ``position``, within the
    index box ``within`` (``(lo, hi)``, ``hi`` exclusive) when one is given.

    ``occlusion_aware`` and ``occlusion_threshold`` (:class:`~entromap.explore.params.ExploreParams`)
    decide :attr:`blocked`.
    """

    def __init__(self, m, position, half: float, occlusion_aware: bool = False,
                 occlusion_threshold: float | None = None, profiler: Profiler | None = None, within=None):
        grid = m.grid
        bounded = grid.bounds is not None
        lo = grid.index(position[None] - half)[0] - 1
        hi = grid.index(position[None] + half)[0] + 2
        if bounded:
            lo, hi = np.maximum(lo, grid.lo_index), np.minimum(hi, grid.hi_index)
        if within is not None:
            lo, hi = np.maximum(lo, within[0]), np.minimum(hi, within[1])
        hi_ = np.maximum(hi, lo + 1)
        self._set(map=m, grid=grid, voxel_size=m.voxel_size, floor=float(grid.bounds[0, 2]) if bounded else 0.0,
                  empty=bool(np.any(hi <= lo)),          # the robot is far outside the bounds
                  lo=lo, hi=hi_, shape=tuple(int(n) for n in hi_ - lo),
                  occlusion_aware=bool(occlusion_aware), occlusion_threshold=occlusion_threshold,
                  profiler=Profiler() if profiler is None else profiler)

    @property
    def planning_region(self):
        """The planner's box of voxel columns: None (the bounds) on a bounded map, else this box's."""
        return None if self.grid.bounds is not None else (self.lo[:2], self.hi[:2])

    @cached_property
    @timed
    def entropy(self) -> np.ndarray:
        """H(C_l), bits, over the region (dense; unobserved voxels at log2 b)."""
        return self.map.dense_entropy(self.lo, self.hi)

    @cached_property
    @timed
    def expected_coverage(self) -> np.ndarray:
        """E[C_l] over the region (dense; unobserved voxels at 0.5)."""
        return self.map.dense_expected_coverage(self.lo, self.hi)

    @cached_property
    @timed
    def observed(self) -> np.ndarray:
        """Which voxels of the region have been observed."""
        return self.map.dense_observed(self.lo, self.hi)

    @cached_property
    @timed
    def covered(self) -> np.ndarray:
        """Which voxels of the region are believed covered (:meth:`VoxelMap.observed_covered`)."""
        return self.map.dense_covered(self.lo, self.hi)

    @cached_property
    def scan_information(self) -> np.ndarray:
        """ΔH(C_l), the entropy one more scan is expected to remove from each voxel
        (:meth:`entromap.VoxelMap.dense_scan_information`)."""
        return self.map.dense_scan_information(self.lo, self.hi)

    @cached_property
    def blocked(self) -> np.ndarray | None:
        """Voxels that hide what lies behind them (occlusion-aware mode), else None."""
        if not self.occlusion_aware:
            return None
        if self.occlusion_threshold is None:
            return self.covered
        return self.expected_coverage > self.occlusion_threshold

    def mask(self, keys) -> np.ndarray:
        """Which voxels of the region are among the packed ``keys`` (int64)."""
        out = np.zeros(self.shape, dtype=bool)
        local = unpack_keys(keys) - self.lo
        inside = np.all((local >= 0) & (local < self.shape), axis=1)
        out[tuple(local[inside].T)] = True
        return out
