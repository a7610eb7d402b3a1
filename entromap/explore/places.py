"""Standing places from which the robot may look at the 3-D frontier, and the scorer that rates them.

The frontier search (:func:`entromap.explore.frontier.frontier_search`) gives the frontier voxels
worth a view; the places are the floor cells the robot's planner reaches with room for its body
(:func:`standing_places`), and :class:`PlaceScorer` rates each by what its camera sees of those
voxels, against the way there (eqs. 30, 32, 33).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from entromap.explore.cost import cost_factor
from entromap.explore.frozen import Frozen
from entromap.explore.reachability import reachability
from entromap.explore.sight import sees, visible_counts
from entromap.navigation import PathField

SPOT_CHUNK = 64
"""Places :meth:`PlaceScorer.best` evaluates at a time, nearest first, before checking its bound."""
CHUNKS_PAST_FIRST = 4
"""Chunks of places evaluated beyond the first that sees the frontier: the search's horizon (the
exact bound, κ being small, would reach metres past it for a better ρ)."""
LATTICE_ABOVE = 2000
"""With more reachable cells than this, places are taken on every other cell each way (0.2 m apart at
ε = 0.1 m): neighbouring cells see nearly the same."""


class StandingPlaces(NamedTuple):
    """Standing places, nearest first: their floor cells, path lengths (m), sensor positions (K, 3),
    reachability ρ (eq. 30) and cost factors ϑ (eq. 32)."""
    cells: np.ndarray
    distance: np.ndarray
    spots: np.ndarray
    rho: np.ndarray
    cost: np.ndarray


def standing_places(field: PathField, height: float, r: float) -> StandingPlaces:
    """The floor cells of ``field`` the planner reaches with room for the body (every other one on a
    large floor), with the sensor at ``height`` (m) and ϑ at range ``r``."""
    cells = np.argwhere(np.isfinite(field.distance) & (field.grid.cost == 1.0))
    if len(cells) > LATTICE_ABOVE:
        cells = cells[(cells[:, 0] % 2 == 0) & (cells[:, 1] % 2 == 0)]
    distance = field.distance[cells[:, 0], cells[:, 1]]
    order = np.argsort(distance, kind="stable")
    cells, distance = cells[order], distance[order]
    spots = np.column_stack([(cells + field.grid.lo + 0.5) * field.grid.cell_m, np.full(len(cells), height)])
    rho = reachability(field.swept_coverage(spots[:, :2]), np.zeros(len(cells), dtype=bool))
    return StandingPlaces(cells, distance, spots, rho, cost_factor(distance, r))


class PlaceScorer(Frozen):
    """Rates standing places by the frontier voxels at ``targets`` (T, 3), of normalised gradients
    ``gradient`` (T,, the steepest first), that their camera sees.

    A target is seen from a place when it lies within ``reach`` (m) and the camera's vertical field
    ``elevation_range`` (rad) with a line of sight crossing no probably covered voxel (``blocking``,
    :func:`~entromap.explore.sight.blocking_distance` over the box at ``origin`` of voxel side
    ``voxel_size``). A place is worth max ‖∇H‖_N of the n targets it sees (eq. 27) · min(1, n / A) ·
    ρ (eq. 30) − κ·ϑ (eq. 32), A = π (r tan α / ε)² the voxels across a view at range r.
    """

    def __init__(self, targets, gradient, blocking, origin, voxel_size: float, reach: float, elevation_range,
                 r: float, alpha: float, kappa: float):
        tan_low, tan_high = np.tan(elevation_range)
        self._set(targets=targets, gradient=gradient, blocking=blocking, origin=origin, voxel_size=voxel_size,
                  reach=reach, tan_low=tan_low, tan_high=tan_high, kappa=kappa,
                  face=np.pi * (r * np.tan(alpha) / voxel_size) ** 2)     # voxels across a view at range r

    def best(self, places: StandingPlaces):
        """(index, value, gradient, share) of the place of the best value, searched nearest first and
        stopped where no place farther on can beat it; None when no place sees a target."""
        spots, rho, cost = places.spots, places.rho, places.cost
        kappa, g_max = self.kappa, float(self.gradient[0])
        value, k, left = -np.inf, -1, CHUNKS_PAST_FIRST
        chosen_gradient = share = 0.0
        for start in range(0, len(spots), SPOT_CHUNK):
            if g_max - kappa * cost[start] <= value or left < 0:
                break                                  # no place farther on can do better, or past the horizon
            if k >= 0:                                 # the horizon counts from the first place that sees some
                left -= 1
            chunk = slice(start, start + SPOT_CHUNK)
            counts, g_seen, v = self._rate(spots[chunk], rho[chunk], cost[chunk], value)
            j = int(np.argmax(v))
            if v[j] > value:
                value, k = float(v[j]), start + j
                chosen_gradient, share = float(g_seen[j]), float(min(1.0, counts[j] / self.face))
        return None if k < 0 else (k, value, chosen_gradient, share)

    def _rate(self, spots, rho, cost, value):
        """Counts and steepest gradients of the targets each of ``spots`` sees, and the places' values
        (−inf for those that see none), counting only what could beat ``value``."""
        kappa, face = self.kappa, self.face
        # a place wins only with value < g · ρ − κ·cost (share ≤ 1), and its share is full at `face`
        with np.errstate(invalid="ignore", divide="ignore"):
            least = np.where(np.isfinite(value), (value + kappa * cost) / rho, -np.inf)
        counts, g_seen = visible_counts(spots, self.targets, self.gradient, self.blocking, self.origin,
                                        self.voxel_size, self.reach, self.tan_low, self.tan_high,
                                        int(np.ceil(face)), least)
        v = np.where(counts > 0, g_seen * np.minimum(1.0, counts / face) * rho - kappa * cost, -np.inf)
        return counts, g_seen, v

    def seen_from(self, spot) -> np.ndarray:
        """Which targets the camera at ``spot`` (3,) sees."""
        return np.array([sees(spot, t, self.blocking, self.origin, self.voxel_size, self.reach, self.tan_low,
                              self.tan_high) for t in self.targets], dtype=bool)


def best_heading(spot, targets, seen, half_fov: float, default) -> tuple[np.ndarray, np.ndarray]:
    """The gaze in Γ (of 72 headings) whose horizontal field holds most of the ``seen`` targets, and
    which of them it holds; targets straight above or below count for every heading."""
    offset = (targets - spot)[:, :2]
    azimuth = np.arctan2(offset[:, 1], offset[:, 0])
    overhead = np.hypot(offset[:, 0], offset[:, 1]) < 1e-9
    headings = np.arange(72) * (2 * np.pi / 72)
    inside = (np.abs(np.remainder(azimuth[None] - headings[:, None] + np.pi, 2 * np.pi) - np.pi) <= half_fov) \
        | overhead[None]
    best = int(np.argmax((inside & seen[None]).sum(axis=1)))
    if not (inside[best] & seen).any():
        return np.asarray(default, dtype=np.float64), seen
    return np.array([np.cos(headings[best]), np.sin(headings[best]), 0.0]), inside[best] & seen
