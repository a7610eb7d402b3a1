"""The scans of the rays traced last, kept by content: a shared batch reaches every teammate, and each
traces it into the same voxels (a :class:`~entromap.map.Scan` depends on the rays, the grid and the
sensor model alone), so a team simulated in one process traces it once rather than once a receiver."""
from __future__ import annotations

import hashlib
import os
import threading
from collections import OrderedDict
from collections.abc import Callable

import numpy as np

RECENT_SCAN_BYTES = 2 << 20
"""Bytes of scans kept (:meth:`~entromap.map.VoxelMap.shared_scan`'s): a team's batch traces to some
20 kB, so about two cycles of the batches of a team of 16; a larger scan is not kept."""


def rays_digest(origin: np.ndarray, points: np.ndarray, max_range: float | None, cut: np.ndarray | None) -> bytes:
    """A 128-bit digest of the rays of a scan: their origin, end points, range and cut flags."""
    h = hashlib.blake2b(digest_size=16)
    h.update(np.float64(-1.0 if max_range is None else max_range).tobytes())
    h.update(np.ascontiguousarray(origin, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(points, dtype=np.float64).tobytes())
    h.update(b"none" if cut is None else np.packbits(cut).tobytes())
    return h.digest()


class RecentScans:
    """The most recently used scans, by key, within ``budget`` bytes of their arrays."""

    def __init__(self, budget: int = RECENT_SCAN_BYTES):
        self.budget = budget
        self._scans: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.held = 0
        """Bytes of the scans kept."""

    def get(self, key, trace: Callable):
        """The scan kept under ``key``, or ``trace()``'s, kept from now on if it fits the budget (the
        least recently used are dropped to make room). Safe from several threads (a mission's host
        integrates its map beside the robots): ``trace`` runs outside the lock."""
        with self._lock:
            scan = self._scans.get(key)
            if scan is not None:
                self._scans.move_to_end(key)
                return scan
        scan = trace()
        size = _size(scan)
        with self._lock:
            if size <= self.budget and key not in self._scans:
                while self.held + size > self.budget:
                    self.held -= _size(self._scans.popitem(last=False)[1])
                self._scans[key] = scan
                self.held += size
        return scan

    def __len__(self) -> int:
        return len(self._scans)

    def _forked(self) -> None:
        # a forked child has none of its parent's threads: a lock one of them held would never be released
        self._lock = threading.Lock()


def _size(scan) -> int:
    return scan.keys.nbytes + scan.counts.nbytes


RECENT = RecentScans()
"""The process's scans, shared by every map in it."""
os.register_at_fork(after_in_child=RECENT._forked)
