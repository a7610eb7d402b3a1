"""Scores of a map against the world's ground truth.

**The boundary layer is not scored.** The floor and walls stand just outside
the mapped volume, their faces on its boundary, so the free voxels of the
bounds' outer layer that face them are empty by volume yet collect the returns
from those surfaces (about half of the noisy end points fall inside). Those
voxels (of the lab at 0.1 m: the bottom layer and the layers along the four
walls where no object stands, 2 535 of 12 628) are left out of every accuracy
score below; voxels of the layer that an object covers in part are scored.
The observed shares still count the whole volume.

* **Coverage**, the map's own quantity: the mean absolute error |E[C] − c|
  over observed voxels against the ground truth's coverage fraction c, split
  into surface voxels (c > 0) and free space (c = 0), and a calibration table:
  observed voxels binned by E[C], each bin's mean E[C] beside its mean c.
* **Occupancy** (E[C] > 0.5), within one voxel: range sensors see surfaces, and
  a voxel holding a surface is often free by volume, so a voxel the map calls
  occupied is right if an obstacle lies in it or in one of its 26 neighbours;
  an occupied voxel of the ground truth that faces free space counts as found
  if the map calls a voxel within one voxel of it occupied. The strict
  voxel-for-voxel scores are reported beside them.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from labsim.groundtruth import grown_coverage

_CUBE = np.ones((3, 3, 3), dtype=bool)
CALIBRATION_BINS = 10
"""E[C] bins of the calibration table, equal widths over [0, 1]."""


class MapScorer:
    """Scores maps of one world at one voxel size."""

    def __init__(self, spec, voxel_size: float):
        self.truth = spec.ground_truth(voxel_size)
        covered_wide, free_wide = _grown(self.truth, spec.solids())
        inner = (slice(1, -1),) * 3
        self.boundary = _boundary_layer(covered_wide) & self.truth.free
        self.scored = ~self.boundary
        self.near_obstacle = ndimage.binary_dilation(covered_wide, _CUBE)[inner]
        faces_free = ndimage.binary_dilation(free_wide, ndimage.generate_binary_structure(3, 1))[inner]
        self.surface = self.truth.occupied & faces_free & self.scored
        self.n_free = max(int(self.truth.free.sum()), 1)

    def _dense(self, m):
        lo, hi = self.truth.grid.lo_index, self.truth.grid.hi_index
        observed = m.dense_observed(lo, hi)
        return observed, m.dense_covered(lo, hi)

    def observed_free_share(self, m) -> float:
        """Share of the ground truth's free voxels the map has observed."""
        observed, _ = self._dense(m)
        return float((observed & self.truth.free).sum() / self.n_free)

    def score(self, m) -> dict:
        """Every score of a map, as the mission summary's ``accuracy``.

        ``coverage_mae``: ``{"all", "surface", "free"}`` mean |E[C] − c| over the observed,
        scored voxels of each kind (None where there are none), and ``"surface_voxels"``,
        ``"free_voxels"`` their numbers; ``calibration``: :meth:`calibration`;
        ``calibration_error``: the voxel-weighted mean |mean E[C] − mean c| over its bins;
        occupied precision and recall within one voxel and strict; ``boundary_voxels``: how
        many voxels the scores leave out; the observed shares of the whole volume and of
        its free voxels.
        """
        observed, predicted = self._dense(m)
        scored_pred = predicted & self.scored
        n_pred = int(scored_pred.sum())
        found = self.surface & ndimage.binary_dilation(predicted, _CUBE)
        truth_occ = self.truth.occupied & self.scored
        strict_tp = int((scored_pred & truth_occ).sum())
        calibration = self.calibration(m)
        n_cal = sum(b["voxels"] for b in calibration)
        return {
            "coverage_mae": self.coverage_mae(m),
            "calibration": calibration,
            "calibration_error": (sum(b["voxels"] * abs(b["mean_expected"] - b["mean_true"])
                                      for b in calibration if b["voxels"]) / n_cal) if n_cal else None,
            "occupied_precision": _ratio(int((scored_pred & self.near_obstacle).sum()), n_pred),
            "occupied_recall": _ratio(int(found.sum()), int(self.surface.sum())),
            "occupied_precision_strict": _ratio(strict_tp, n_pred),
            "occupied_recall_strict": _ratio(strict_tp, int(truth_occ.sum())),
            "boundary_voxels": int(self.boundary.sum()),
            "observed_share": float(observed.mean()),
            "observed_free_share": float((observed & self.truth.free).sum() / self.n_free),
        }

    def _scored_coverage(self, m):
        """E[C] and true coverage c of the observed voxels outside the boundary layer."""
        lo, hi = self.truth.grid.lo_index, self.truth.grid.hi_index
        keep = m.dense_observed(lo, hi) & self.scored
        return m.dense_expected_coverage(lo, hi)[keep], self.truth.coverage[keep]

    def coverage_mae(self, m) -> dict:
        """Mean |E[C] − c| over observed voxels: all, surface (c > 0) and free (c = 0), with their counts."""
        expected, true = self._scored_coverage(m)
        err = np.abs(expected - true)
        surface = true > 0
        return {"all": _mean(err), "surface": _mean(err[surface]), "free": _mean(err[~surface]),
                "surface_voxels": int(surface.sum()), "free_voxels": int((~surface).sum())}

    def calibration(self, m, bins: int = CALIBRATION_BINS) -> list[dict]:
        """Observed voxels binned by E[C]: per bin its range, voxel count, mean E[C] and mean true c."""
        expected, true = self._scored_coverage(m)
        which = np.minimum((expected * bins).astype(np.int64), bins - 1)
        table = []
        for b in range(bins):
            sel = which == b
            table.append({"lo": b / bins, "hi": (b + 1) / bins, "voxels": int(sel.sum()),
                          "mean_expected": _mean(expected[sel]), "mean_true": _mean(true[sel])})
        return table


class FreeVolumeTracker:
    """When a map first observed a given share of some of the ground truth's voxels (the free ones, say).

    Parameters
    ----------
    grid : entromap.geometry.VoxelGrid
        The ground truth's bounded grid.
    voxels : (X, Y, Z) bool array
        The voxels over the grid's bounds to be observed.
    fraction : float
        The share whose first time is recorded in :attr:`reached_at`.
    """

    def __init__(self, grid, voxels, fraction: float):
        self.lo, self.hi = grid.lo_index, grid.hi_index
        self.voxels = np.asarray(voxels, dtype=bool)
        self.n = max(int(self.voxels.sum()), 1)
        self.fraction = fraction
        self.reached_at: float | None = None

    def share(self, m) -> float:
        """Share of the voxels the map ``m`` has observed (a look-up per observed voxel, not a pass
        over the bounds: it runs after every cycle)."""
        return m.count_within(self.voxels, self.lo) / self.n

    def update(self, m, time_s: float) -> None:
        if self.reached_at is None and self.share(m) >= self.fraction:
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


def _mean(values: np.ndarray) -> float | None:
    return float(values.mean()) if len(values) else None


def _grown(truth, solids) -> tuple[np.ndarray, np.ndarray]:
    """Coverage > 0 and coverage == 0 over the bounds grown by one voxel on every side: the
    ground truth's inside, and the outer shell sampled (:func:`~labsim.groundtruth.grown_coverage`)."""
    coverage = grown_coverage(truth, solids, truth.grid.lo_index - 1, truth.grid.hi_index + 1)
    return coverage > 0, coverage == 0.0


def _boundary_layer(covered_wide: np.ndarray) -> np.ndarray:
    """Voxels of the bounds' outer layer whose face neighbour just outside the bounds is covered in part.

    ``covered_wide`` is the coverage > 0 mask of the bounds grown by one voxel on every side;
    the result has the shape of the bounds.
    """
    inner = covered_wide[1:-1, 1:-1, 1:-1]
    out = np.zeros(inner.shape, dtype=bool)
    for axis in range(3):
        for side, outside in ((0, 0), (-1, -1)):
            face = [slice(1, -1)] * 3
            face[axis] = outside
            layer = [slice(None)] * 3
            layer[axis] = side
            out[tuple(layer)] |= covered_wide[tuple(face)]
    return out
