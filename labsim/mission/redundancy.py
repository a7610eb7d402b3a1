"""Duplicated work: the entropy a robot's scan removes from voxels a teammate scanned shortly before.

The host's map collector reports every batch it integrates into the team map (which robot, when, the
voxels the scan touched and the entropy it removed from each); a voxel a teammate's scan touched
within :data:`REDUNDANCY_WINDOW_S` before counts the entropy removed from it as redundant: a second
robot looking where the first just looked. From the team map of true poses, so an evaluation the
robots know nothing of.
"""
from __future__ import annotations

import numpy as np

from entromap.geometry import unpack_keys

REDUNDANCY_WINDOW_S = 60.0
"""A teammate's scan of a voxel this long before makes a scan of it redundant, s."""


class RedundancyTracker:
    """When each robot last scanned each voxel of the bounds, and the redundant entropy so far, bits."""

    def __init__(self, grid, robots: int, window_s: float = REDUNDANCY_WINDOW_S):
        self.grid, self.window_s = grid, float(window_s)
        self.last = np.full((grid.n_voxels, robots), -np.inf)
        self.bits = 0.0

    def add(self, keys: np.ndarray, removed_bits: np.ndarray, robot: int, time_s: float) -> None:
        """Robot ``robot``'s scan at ``time_s`` touched the voxels ``keys`` (packed) and removed
        ``removed_bits`` from each."""
        index = unpack_keys(keys)
        inside = self.grid.inside(index)
        flat = np.ravel_multi_index((index[inside] - self.grid.lo_index).T, self.grid.shape)
        others = np.delete(self.last[flat], robot, axis=1)
        recent = (others >= time_s - self.window_s).any(axis=1)
        self.bits += float(np.asarray(removed_bits)[inside][recent].sum())
        self.last[flat, robot] = time_s
