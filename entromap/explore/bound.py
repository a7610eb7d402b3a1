"""Branch and bound over views: what a view can still gain, bounded before its cone is walked.

A view's gain is a cone sum (:func:`~entromap.explore.cones.cone_sums`) of non-negative
weights over the voxels it sees, which lie within the axis-aligned box that bounds its gaze
axis's offsets; so the sum of the weights over that box, read in eight look-ups of a summed-volume
table, bounds it. With λ and η at most 1 (eqs. 29, 31) and ρ and the way's length known before any
cone is walked, that bounds the view's utility too. :func:`best_first` then evaluates views by
decreasing bound and stops once no remaining bound reaches the best exact values found: the search
costs what the views that could still win cost, not what all Γ does, and its choice is the
exhaustive search's (the same values, so the same argmax, ties to the first).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from entromap.explore.cones import ConeTable

CHUNK = 256
"""Views evaluated at a time, best bound first, between checks of the bounds."""
_SLACK = 1e-9
"""Relative slack on a box sum, for the rounding of the summed-volume table's differences."""


def summed_volume(weights: np.ndarray) -> np.ndarray:
    """S of shape (X + 1, Y + 1, Z + 1): S[i, j, k] = Σ weights[:i, :j, :k] (float64)."""
    table = np.zeros(tuple(n + 1 for n in weights.shape))
    table[1:, 1:, 1:] = np.asarray(weights, dtype=np.float64).cumsum(0).cumsum(1).cumsum(2)
    return table


def box_sums(table: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Σ of the weights of :func:`summed_volume` ``table`` over each box lo <= index < hi ((n, 3), clipped
    to the volume), by inclusion and exclusion of its eight corners."""
    top = np.array(table.shape) - 1
    lo, hi = np.clip(lo, 0, top), np.clip(hi, 0, top)
    hi = np.maximum(hi, lo)
    out = np.zeros(len(lo))
    for corner in range(8):
        pick = [(corner >> d) & 1 for d in range(3)]
        at = tuple(np.where(pick[d], hi[:, d], lo[:, d]) for d in range(3))
        out += (-1) ** (3 - sum(pick)) * table[at]
    return out


def cone_extents(table: ConeTable) -> tuple[np.ndarray, np.ndarray]:
    """Per gaze axis of ``table``, the least and greatest offsets (D, 3) of its in-cone entries
    (zeros for an axis without any)."""
    n = len(table.starts) - 1
    lo, hi = np.zeros((n, 3), dtype=np.int64), np.zeros((n, 3), dtype=np.int64)
    axis = np.repeat(np.arange(n), np.diff(table.starts))[table.in_cone]
    offsets = table.offsets[table.in_cone]
    if len(axis):
        np.minimum.at(lo, axis, offsets)
        np.maximum.at(hi, axis, offsets)
    return lo, hi


def cone_bounds(table: ConeTable, sat: np.ndarray, origins, axes) -> np.ndarray:
    """Upper bounds of :func:`~entromap.explore.cones.cone_sums` of the weights summed in ``sat``
    (:func:`summed_volume`) over the views at ``origins`` (n, 3) with gaze ``axes`` (n,), with or
    without occlusion: the sums over the boxes that bound their cones."""
    lo, hi = cone_extents(table)
    origins, axes = np.asarray(origins, dtype=np.int64), np.asarray(axes, dtype=np.int64)
    sums = box_sums(sat, origins + lo[axes], origins + hi[axes] + 1)
    return sums + _SLACK * (abs(sums) + sat[-1, -1, -1] + 1.0)


def best_first(bounds: np.ndarray, evaluate: Callable[[np.ndarray], np.ndarray], places: int = 1,
               chunk: int = CHUNK) -> np.ndarray:
    """The exact values of the views that may rank among the best ``places``, −inf for the others.

    Views are evaluated (``evaluate(indices) -> values``) ``chunk`` at a time by decreasing
    ``bounds`` (upper bounds of their values, −inf for views that cannot count), until every
    remaining bound is below the ``places``-th best value found, or at most 0 with no value
    above 0 (then nothing positive is left to find). Every view left out is worth less than those
    found, so the argmax of the result (and its runner-up) is that of all the values.
    """
    bounds = np.asarray(bounds, dtype=np.float64)
    values = np.full(len(bounds), -np.inf)
    order = np.argsort(-bounds, kind="stable")
    order = order[np.isfinite(bounds[order])]
    top = np.full(places, -np.inf)                  # the best `places` values so far, best first
    for start in range(0, len(order), chunk):
        head = bounds[order[start]]
        if head < top[-1] or (head <= 0 and top[0] <= 0):
            break
        part = order[start:start + chunk]
        values[part] = evaluate(part)
        top = np.sort(np.concatenate([top, values[part]]))[::-1][:places]
    return values
