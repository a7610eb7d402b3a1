"""Compile the cone sums for the body flags of every team size (bootstrap's warm-up).

A selection ORs its teammates' body flags over each view in the narrowest integer with a bit per
teammate (:func:`~entromap.explore.team_region.flag_dtype`), and numba compiles a kernel once per
flag type: the short missions of the warm-up reach only the 8-bit one. Without this, the first
mission of 10 or more robots on a fresh checkout stalls some seconds in mid-run while two kernels
compile.
"""
from entromap.explore.cones import GazeRing, cone_sums, cone_table   # entromap before NumPy (the README)
from entromap.explore.team_region import MAX_TEAMMATES, flag_dtype

import numpy as np  # noqa: E402

ring = GazeRing(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), 12)
weights = np.ones((2, 8, 8, 8))
blocked = np.zeros((8, 8, 8), dtype=bool)
for dtype in sorted({flag_dtype(n) for n in range(1, MAX_TEAMMATES + 1)}, key=lambda d: d.itemsize):
    bits = np.zeros((8, 8, 8), dtype=dtype)
    for occlusion in (False, True):
        table = cone_table(ring, 3.0, 0.5, with_ancestors=occlusion)
        cone_sums(table, np.full((1, 3), 4), np.zeros(1, dtype=np.int64), weights, bits,
                  blocked if occlusion else None)
