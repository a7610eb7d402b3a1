"""Scores of a map against the world's ground truth."""
from __future__ import annotations

import numpy as np


def accuracy(m, truth) -> dict:
    """Occupied precision and recall (E[C] > 0.5 on observed voxels), and the observed shares."""
    lo, hi = truth.grid.lo_index, truth.grid.hi_index
    observed = m.dense_observed(lo, hi)
    predicted = observed & (m.dense_expected_coverage(lo, hi) > 0.5)
    tp = int(np.sum(predicted & truth.occupied))
    return {
        "occupied_precision": tp / int(predicted.sum()) if predicted.any() else None,
        "occupied_recall": tp / int(truth.occupied.sum()) if truth.occupied.any() else None,
        "observed_share": float(observed.mean()),
        "observed_free_share": float((observed & truth.free).sum() / max(int(truth.free.sum()), 1)),
    }


class FreeVolumeTracker:
    """When the map first observed a given share of the ground truth's free voxels."""

    def __init__(self, truth, fraction: float):
        self.truth = truth
        self.fraction = fraction
        self.n_free = max(int(truth.free.sum()), 1)
        self.reached_at: float | None = None

    def update(self, m, time_s: float) -> None:
        if self.reached_at is None:
            seen = m.dense_observed(self.truth.grid.lo_index, self.truth.grid.hi_index) & self.truth.free
            if seen.sum() >= self.fraction * self.n_free:
                self.reached_at = time_s


def team_metrics(own_observed: list[int], union_observed: int) -> dict:
    """Overlap rate (Σ per-robot observed voxels / union − 1) and workload balance (their CV)."""
    counts = np.asarray(own_observed, dtype=float)
    return {
        "observed_voxels": {str(i): int(c) for i, c in enumerate(counts)},
        "overlap_rate": float(counts.sum() / union_observed - 1.0) if union_observed else 0.0,
        "workload_cv": float(counts.std() / counts.mean()) if counts.mean() > 0 else 0.0,
    }
