"""Scores of a map against the world's ground truth.

Range sensors see surfaces, and the floor and walls that bound the mapped
volume lie on its boundary, so voxels holding a surface are often free by
volume. Occupancy is therefore scored within one voxel: a voxel the map calls
occupied (observed, E[C] > 0.5) is right if an obstacle lies in it or in one
of its 26 neighbours (the world's geometry just outside the bounds included);
an occupied voxel of the ground truth that faces free space counts as found
if the map calls a voxel within one voxel of it occupied. The strict
voxel-for-voxel scores are reported beside them.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from labsim.groundtruth import compute_ground_truth

_CUBE = np.ones((3, 3, 3), dtype=bool)


class MapScorer:
    """Scores maps of one world at one voxel size."""

    def __init__(self, spec, voxel_size: float):
        self.truth = spec.ground_truth(voxel_size)
        grid = self.truth.grid
        eps = grid.voxel_size
        wide = compute_ground_truth(spec.solids(), ((grid.lo_index - 1) * eps, (grid.hi_index + 1) * eps), eps)
        inner = (slice(1, -1),) * 3
        self.near_obstacle = ndimage.binary_dilation(wide.coverage > 0, _CUBE)[inner]
        faces_free = ndimage.binary_dilation(wide.free, ndimage.generate_binary_structure(3, 1))[inner]
        self.surface = self.truth.occupied & faces_free
        self.n_free = max(int(self.truth.free.sum()), 1)

    def _dense(self, m):
        lo, hi = self.truth.grid.lo_index, self.truth.grid.hi_index
        observed = m.dense_observed(lo, hi)
        return observed, observed & (m.dense_expected_coverage(lo, hi) > 0.5)

    def observed_free_share(self, m) -> float:
        """Share of the ground truth's free voxels the map has observed."""
        observed, _ = self._dense(m)
        return float((observed & self.truth.free).sum() / self.n_free)

    def score(self, m) -> dict:
        """Occupied precision and recall (within one voxel, and strict), and the observed shares."""
        observed, predicted = self._dense(m)
        n_pred = int(predicted.sum())
        found = self.surface & ndimage.binary_dilation(predicted, _CUBE)
        strict_tp = int((predicted & self.truth.occupied).sum())
        return {
            "occupied_precision": _ratio(int((predicted & self.near_obstacle).sum()), n_pred),
            "occupied_recall": _ratio(int(found.sum()), int(self.surface.sum())),
            "occupied_precision_strict": _ratio(strict_tp, n_pred),
            "occupied_recall_strict": _ratio(strict_tp, int(self.truth.occupied.sum())),
            "observed_share": float(observed.mean()),
            "observed_free_share": float((observed & self.truth.free).sum() / self.n_free),
        }


class FreeVolumeTracker:
    """When the map first observed a given share of the ground truth's free voxels."""

    def __init__(self, scorer: MapScorer, fraction: float):
        self.scorer = scorer
        self.fraction = fraction
        self.reached_at: float | None = None

    def update(self, m, time_s: float) -> None:
        if self.reached_at is None and self.scorer.observed_free_share(m) >= self.fraction:
            self.reached_at = time_s


def team_metrics(own_observed: list[int], union_observed: int) -> dict:
    """Overlap rate (Σ per-robot observed voxels / union − 1) and workload balance (their CV)."""
    counts = np.asarray(own_observed, dtype=float)
    return {
        "observed_voxels": {str(i): int(c) for i, c in enumerate(counts)},
        "overlap_rate": float(counts.sum() / union_observed - 1.0) if union_observed else 0.0,
        "workload_cv": float(counts.std() / counts.mean()) if counts.mean() > 0 else 0.0,
    }


def _ratio(a: int, b: int) -> float | None:
    return a / b if b else None
