"""Choosing the useful measurements to share, and the shared batch S_k = (x_k, U_k) (paper §IV).

From a batch V_k a robot shares the subset U_k whose integration reduces the
map's entropy the most: each ray's reduction is what integrating it alone
would remove now (:meth:`VoxelMap.ray_information`). Rays crossing
already-known space remove little and are dropped, which is what keeps the
traffic small.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from entromap.geometry import as_point, as_points
from entromap.map import VoxelMap
from entromap.validate import integer, non_negative

DEFAULT_THRESHOLD_BITS = 1.0
"""A ray must remove more than this (bits). A ray is one observation of each voxel
it meets (:meth:`VoxelMap.ray_information`), in either evidence mode: it removes
0.22 bits from an unexplored voxel, 0.33, 0.29 and 0.22 from one observed 1, 2 and 4
times, and 0.14 at 8. Under per-ray evidence one scan observes a voxel up to four
times, so 1 bit asks a ray to reach about five voxels that at most one scan has
seen, or eight that two scans have; rays through space more scans have covered
fall below it and stay unshared, which is what keeps the traffic small."""

DEFAULT_MAX_POINTS = 2000
"""Cap per batch: 2000 points are 24 kB as float32, about a tenth of a 160x120
stereo cloud; the ranking keeps the most informative ones."""


def select_useful(m: VoxelMap, points: ArrayLike, origin: ArrayLike, threshold_bits: float = DEFAULT_THRESHOLD_BITS,
                  max_points: int = DEFAULT_MAX_POINTS, max_range: float | None = None) -> np.ndarray:
    """Indices of U_k ⊆ V_k: rays removing more than ``threshold_bits``, best first, at most ``max_points``.

    Parameters
    ----------
    m : entromap.VoxelMap
        The map the batch is judged against (before integrating it).
    points : (N, 3) array
        End points of the batch's rays, m.
    origin : (3,) array
        Sensor position x_k, m.
    threshold_bits : float
        Least entropy reduction (bits) of a useful ray, >= 0.
    max_points : int
        Cap on |U_k|, >= 0.
    max_range : float, optional
        As for :meth:`VoxelMap.integrate`.

    Returns
    -------
    (K,) int64
        Indices into ``points``, by decreasing reduction (ties by index).
    """
    pts = as_points(points)
    org = as_point(origin, "origin")
    threshold = non_negative("threshold_bits", threshold_bits)
    integer("max_points", max_points, 0)
    if len(pts) == 0 or max_points == 0:
        return np.empty(0, dtype=np.int64)
    gain = m.ray_information(pts, org, max_range)
    useful = np.flatnonzero(gain > threshold)
    order = np.argsort(-gain[useful], kind="stable")
    return useful[order[:max_points]].astype(np.int64)


_MAGIC = b"EMSK"
_VERSION = 1
_HEADER = struct.Struct("<4sBI3d")     # magic, version, point count, origin (float64)


@dataclass(frozen=True)
class MeasurementBatch:
    """S_k = (x_k, U_k): a sensor position and the measurement end points shared from it.

    Serialised compactly: the origin as float64 and the points as float32,
    which keeps them to within about 6e-8 of their magnitude (0.5 µm for a lab
    of a few metres), far below the voxel size.
    """

    origin: np.ndarray
    points: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "origin", as_point(self.origin, "MeasurementBatch.origin"))
        pts = np.asarray(self.points)
        if pts.size == 0:
            pts = np.empty((0, 3))
        object.__setattr__(self, "points", as_points(pts, "MeasurementBatch.points"))

    def __len__(self) -> int:
        return len(self.points)

    def to_bytes(self) -> bytes:
        """Serialise: a 33-byte header and 12 bytes per point."""
        return (_HEADER.pack(_MAGIC, _VERSION, len(self.points), *self.origin)
                + self.points.astype("<f4").tobytes())

    @classmethod
    def from_bytes(cls, data: bytes) -> "MeasurementBatch":
        """Inverse of :meth:`to_bytes`; a foreign or truncated message is a ValueError."""
        data = bytes(data)
        if len(data) < _HEADER.size:
            raise ValueError(f"measurement batch: {len(data)} bytes is shorter than its header")
        magic, version, n, *origin = _HEADER.unpack_from(data)
        if magic != _MAGIC:
            raise ValueError(f"measurement batch: bad magic {magic!r}")
        if version != _VERSION:
            raise ValueError(f"measurement batch: unsupported version {version}")
        if len(data) != _HEADER.size + 12 * n:
            raise ValueError(f"measurement batch: {len(data)} bytes for {n} points, expected {_HEADER.size + 12 * n}")
        pts = np.frombuffer(data, dtype="<f4", offset=_HEADER.size).reshape(n, 3).astype(np.float64)
        return cls(np.array(origin), pts)
