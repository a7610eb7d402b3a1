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

FIELDS = ("keys", "latest_s", "latest_robot", "other_s")
"""The tracker's arrays, one entry per voxel scanned so far (:meth:`RedundancyTracker.arrays`)."""


class RedundancyTracker:
    """For each voxel scanned so far, when and by whom it was last scanned and when last by any other
    robot; the redundant entropy so far, bits.

    Only the scanned voxels are held (sorted packed keys, 26 bytes each), not the bounds: the latest
    scan and the latest by a robot other than its scanner are enough to know when anyone but a given
    robot last scanned a voxel.
    """

    def __init__(self, grid, robots: int, window_s: float = REDUNDANCY_WINDOW_S):
        self.grid, self.robots, self.window_s = grid, int(robots), float(window_s)
        self.keys = np.empty(0, dtype=np.int64)
        self.latest_s = np.empty(0)                          # time of the latest scan
        self.latest_robot = np.empty(0, dtype=np.int16)      # its robot
        self.other_s = np.empty(0)                           # the latest scan by any other robot (-inf: none)
        self.bits = 0.0

    def add(self, keys: np.ndarray, removed_bits: np.ndarray, robot: int, time_s: float) -> None:
        """Robot ``robot``'s scan at ``time_s`` touched the voxels ``keys`` (packed, sorted, unique)
        and removed ``removed_bits`` from each."""
        keys = np.asarray(keys, dtype=np.int64)
        inside = self.grid.inside(unpack_keys(keys))
        keys, removed = keys[inside], np.asarray(removed_bits)[inside]
        at = np.searchsorted(self.keys, keys)
        known = at < len(self.keys)
        known[known] = self.keys[at[known]] == keys[known]
        seen = at[known]
        mine = self.latest_robot[seen] == robot
        by_others = np.where(mine, self.other_s[seen], self.latest_s[seen])
        self.bits += float(removed[known][by_others >= time_s - self.window_s].sum())
        self.other_s[seen] = by_others
        self.latest_s[seen], self.latest_robot[seen] = time_s, robot
        new, n = at[~known], int((~known).sum())
        self.keys = np.insert(self.keys, new, keys[~known])
        self.latest_s = np.insert(self.latest_s, new, np.full(n, float(time_s)))
        self.latest_robot = np.insert(self.latest_robot, new, np.full(n, robot, dtype=np.int16))
        self.other_s = np.insert(self.other_s, new, np.full(n, -np.inf))

    def arrays(self) -> dict[str, np.ndarray]:
        """The record, for a checkpoint: :data:`FIELDS`."""
        return {name: getattr(self, name) for name in FIELDS}

    def restore(self, arrays: dict[str, np.ndarray], bits: float) -> None:
        """The record of :meth:`arrays` and the redundant bits so far; ValueError if it does not fit."""
        n = len(arrays["keys"])
        if any(arrays[f].ndim != 1 or len(arrays[f]) != n for f in FIELDS) or np.any(np.diff(arrays["keys"]) <= 0):
            raise ValueError("its redundancy record is not one sorted entry per voxel")
        robots = arrays["latest_robot"]
        if n and (robots.min() < 0 or robots.max() >= self.robots):
            raise ValueError(f"its redundancy record names robots outside 0-{self.robots - 1}")
        for name, dtype in zip(FIELDS, (np.int64, np.float64, np.int16, np.float64)):
            setattr(self, name, np.asarray(arrays[name], dtype=dtype))
        self.bits = float(bits)
