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

import numba
import numpy as np

from entromap.cores import deal
from entromap.explore.cones import ConeTable

CHUNK = 128
"""Views evaluated at a time, best bound first, between checks of the bounds."""
MAX_CHUNK = 16 * CHUNK
"""The most views evaluated at a time while none is worth anything yet (see :func:`best_first`)."""
BLOCK = 4
"""Side, in voxels, of the cubes of offsets a cone is bounded by, a box in each."""
COARSE_BLOCK = 8
"""The cubes' side of a first bound, about a third as dear: the views it puts below their gain's least
share are dropped before their ways are found (late in a mission, most of a whole map's)."""
_SLACK = 1e-9
"""Relative slack on a box sum, for the rounding of the summed-volume table's differences."""


def summed_volume(weights: np.ndarray) -> np.ndarray:
    """S of shape (X + 1, Y + 1, Z + 1): S[i, j, k] = Σ max(weights, 0)[:i, :j, :k] (float64); negative
    weights (a gain's rounding) count as nothing, so that box sums bound cone sums."""
    table = np.zeros(tuple(n + 1 for n in np.shape(weights)))
    inner = table[1:, 1:, 1:]
    np.maximum(weights, 0.0, out=inner)
    for axis in range(3):                    # in place: a whole map's table holds no copies of itself
        np.cumsum(inner, axis=axis, out=inner)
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


def cone_blocks(table: ConeTable, block: int = BLOCK) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The in-cone entries of each gaze axis of ``table`` grouped by the cube of ``block``³ offsets they
    fall in, and the least box holding each group: ``starts`` (D + 1,) (axis d owns groups
    ``starts[d]:starts[d + 1]``), and the groups' least and greatest offsets (G, 3). The groups are
    disjoint, so the sums over their boxes add up to a bound of the cone's sum."""
    reach = max(int(table.offsets.max(initial=0)), -int(table.offsets.min(initial=0))) // block + 1
    return _blocks(table.starts, table.offsets, table.in_cone, block, reach)


@numba.njit(cache=True)
def _blocks(starts, offsets, in_cone, block, reach):
    side = 2 * reach + 1
    slot = np.full(side ** 3, -1, np.int64)            # the group of each cube of the axis at hand
    n_groups = 0
    for d in range(len(starts) - 1):                   # counted first: a table's offsets far outnumber its groups
        first = n_groups
        for k in range(starts[d], starts[d + 1]):
            c = _cube(offsets[k], block, reach, side)
            if in_cone[k] and slot[c] < first:
                slot[c] = n_groups
                n_groups += 1
    slot[:] = -1
    lo, hi = np.empty((n_groups, 3), np.int64), np.empty((n_groups, 3), np.int64)
    out_starts = np.zeros(len(starts), np.int64)
    g = 0
    for d in range(len(starts) - 1):
        first = g
        for k in range(starts[d], starts[d + 1]):
            if not in_cone[k]:
                continue
            c = _cube(offsets[k], block, reach, side)
            if slot[c] < first:                         # a cube not met yet on this axis
                slot[c] = g
                lo[g], hi[g] = offsets[k], offsets[k]
                g += 1
            j = slot[c]
            for i in range(3):
                lo[j, i] = min(lo[j, i], offsets[k, i])
                hi[j, i] = max(hi[j, i], offsets[k, i])
        out_starts[d + 1] = g
    return out_starts, lo, hi


@numba.njit(cache=True, inline="always")
def _cube(offset, block, reach, side):
    """The index of the cube of ``block``³ offsets that ``offset`` falls in."""
    c = 0
    for i in range(3):
        c = c * side + offset[i] // block + reach
    return c


def cone_bounds(table: ConeTable, sat: np.ndarray, origins, axes, which=None, block: int = BLOCK) -> np.ndarray:
    """Upper bounds of :func:`~entromap.explore.cones.cone_sums` of the weights summed in ``sat``
    (:func:`summed_volume`) over the views at ``origins`` (n, 3) with gaze ``axes`` (n,), with or
    without occlusion: the sums over the boxes of their cones' groups (:func:`cone_blocks` of
    ``block``: larger blocks, fewer and looser boxes). Given ``which`` (m,), the views are at
    ``origins[which]`` with gaze ``axes`` (m,): a fan's many views at few candidates need not gather
    their apexes."""
    starts, least, most = cone_blocks(table, block)
    origins = np.ascontiguousarray(origins, dtype=np.int64).reshape(-1, 3)
    which = np.arange(len(origins)) if which is None else np.ascontiguousarray(which, dtype=np.int64)
    sums = np.zeros(len(which))
    deal(_block_sums, sat, starts, least, most, origins, which, np.ascontiguousarray(axes, dtype=np.int64), sums)
    slack = sums + sat[-1, -1, -1]                      # in place: a whole map's fan is large
    slack += 1.0
    slack *= _SLACK
    return np.add(sums, slack, out=sums)


@numba.njit(cache=True, nogil=True)
def _block_sums(sat, starts, least, most, origins, which, axes, out, first, step):
    """:func:`cone_bounds` of the views first, first + step, ... (:func:`entromap.cores.deal`)."""
    top = np.array(sat.shape) - 1
    lo, hi = np.zeros(3, np.int64), np.zeros(3, np.int64)
    for n in range(first, len(which), step):
        o = origins[which[n]]
        for g in range(starts[axes[n]], starts[axes[n] + 1]):
            for d in range(3):
                lo[d] = min(max(o[d] + least[g, d], 0), top[d])
                hi[d] = min(max(o[d] + most[g, d] + 1, lo[d]), top[d])
            out[n] += (sat[hi[0], hi[1], hi[2]] - sat[lo[0], hi[1], hi[2]] - sat[hi[0], lo[1], hi[2]]
                       - sat[hi[0], hi[1], lo[2]] + sat[lo[0], lo[1], hi[2]] + sat[lo[0], hi[1], lo[2]]
                       + sat[hi[0], lo[1], lo[2]] - sat[lo[0], lo[1], lo[2]])


def best_first(bounds: np.ndarray, evaluate: Callable[[np.ndarray], np.ndarray], places: int = 1,
               chunk: int = CHUNK) -> np.ndarray:
    """The exact values of the views that may rank among the best ``places``, −inf for the others.

    Views are evaluated (``evaluate(indices) -> values``) ``chunk`` at a time by decreasing
    ``bounds`` (upper bounds of their values, −inf for views that cannot count), until every
    remaining bound is below the ``places``-th best value found, or at most 0 with no value
    above 0 (then nothing positive is left to find). Every view left out is worth less than those
    found, so the argmax of the result (and its runner-up) is that of all the values. While no
    view evaluated is worth anything (−inf: below its gain's least share), no bound above 0 can be
    cut, so the parts double, up to :data:`MAX_CHUNK`: a search that finds nothing, late in a
    mission, evaluates the same views in a few calls.
    """
    bounds = np.asarray(bounds, dtype=np.float64)
    values = np.full(len(bounds), -np.inf)
    order = np.argsort(-bounds, kind="stable")
    order = order[np.isfinite(bounds[order])]
    top = np.full(places, -np.inf)                  # the best `places` values so far, best first
    start, size = 0, chunk
    while start < len(order):
        head = bounds[order[start]]
        if head < top[-1] or (head <= 0 and top[0] <= 0):
            break
        part = order[start:start + size]
        values[part] = evaluate(part)
        top = np.sort(np.concatenate([top, values[part]]))[::-1][:places]
        start += size
        size = min(2 * size, max(chunk, MAX_CHUNK)) if top[0] == -np.inf else chunk
    return values
