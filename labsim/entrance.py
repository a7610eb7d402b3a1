"""A team's start poses at a world's entrance: a cluster that grows from the door into the world.

The robots stand on a hexagonal lattice, ``2 r + gap`` apart, anchored at the entrance and aligned
with its heading. The cluster takes the lattice points nearest the entrance along the floor: breadth
first over neighbouring points a body can drive between, ties by straight distance, so a corridor
holds a queue, a room a half-disc, and no robot stands behind a wall from its teammates. A point is
kept only where a body stands the gap away from every solid, and with nothing overhead (the
ceiling camera must see its markers): each robot's sonars then read at least the gap all round, so
it can acquire where it starts. Every robot faces the entrance's heading.

The poses come in the order the robots leave: the one farthest from the door first (nobody stands
between it and the world), the one at the door last.
"""
from __future__ import annotations

import math

import numpy as np

from labsim.world import WorldSpec

RASTER_M = 0.02
"""Cell of the clearance raster the lattice is searched on. Its distances are good to half a cell, so a
point keeps at least one cell clear beyond the body; a solid thinner than a cell can slip between cell
centres, and the simulation's contact check at the start poses refuses it (naming the pose)."""
MAX_ANCHOR_DRAWS = 100
"""Jittered entrances tried before the cluster stays at the declared one."""
_NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, -1), (-1, 1))


class EntranceCluster:
    """Start poses at ``spec.entrance`` for any team size the floor there holds.

    Parameters
    ----------
    spec : WorldSpec
    radius_m, height_m : float
        The robot's footprint radius and height (m).
    gap_m : float
        Free space between the bodies of neighbouring robots, and between a body and any solid (m).
    """

    def __init__(self, spec: WorldSpec, radius_m: float, height_m: float, gap_m: float):
        self.spec = spec
        self.radius_m, self.height_m = float(radius_m), float(height_m)
        self.spacing_m = 2 * self.radius_m + float(gap_m)
        self._margin_m = max(float(gap_m), RASTER_M)
        self._clearance = spec.clearance_map(self.height_m, RASTER_M)
        boxes = np.array([s.aabb() for s in spec.solids()]).reshape(-1, 2, 3)
        self._overhead = boxes[boxes[:, 0, 2] >= self.height_m][:, :, :2]   # (K, 2, 2) xy boxes above the body

    def poses(self, n: int, anchor=None) -> list[tuple[float, float, float]]:
        """``n`` start poses (x, y, yaw) in the order of departure, at ``anchor`` (x, y; default the
        entrance). ValueError naming the world when the floor there holds fewer robots."""
        x0, y0, yaw = self.spec.entrance
        ax, ay = (x0, y0) if anchor is None else (float(anchor[0]), float(anchor[1]))
        points = self._nearest_points(n, np.array([ax, ay]), yaw)
        if len(points) < n:
            raise ValueError(f"{self.spec.path}: the entrance at ({ax:g}, {ay:g}) holds {len(points)} "
                             f"robot(s) {self.spacing_m:.2f} m apart, not {n}")
        return [(float(x), float(y), float(yaw)) for x, y in points[::-1]]

    def jittered(self, n: int, jitter_m: float, rng: np.random.Generator | None) -> list[tuple[float, float, float]]:
        """:meth:`poses` at the entrance moved by a uniform draw within ``jitter_m`` (m), re-drawn
        until the team fits there; at the entrance itself when no draw does."""
        for _ in range(MAX_ANCHOR_DRAWS if jitter_m > 0 else 0):
            r, a = jitter_m * math.sqrt(rng.uniform()), rng.uniform(0.0, 2 * math.pi)
            anchor = (self.spec.entrance[0] + r * math.cos(a), self.spec.entrance[1] + r * math.sin(a))
            try:
                return self.poses(n, anchor)
            except ValueError:
                continue
        return self.poses(n)

    def _nearest_points(self, n: int, anchor: np.ndarray, yaw: float) -> list[np.ndarray]:
        """Up to ``n`` free lattice points, nearest the anchor along the floor first."""
        u = np.array([math.cos(yaw), math.sin(yaw)])
        basis = self.spacing_m * np.stack([u, 0.5 * u + math.sqrt(3) / 2 * np.array([-u[1], u[0]])])
        at = {(0, 0): anchor}
        if not self._free(anchor[None])[0]:
            return []
        level, seen, found, hops = [(0, 0)], {(0, 0)}, [], 0
        while level and len(found) < n:
            found += [(hops, float(np.hypot(*(at[k] - anchor))), k) for k in level]
            nxt = []
            for key in level:
                new = [k for k in ((key[0] + da, key[1] + db) for da, db in _NEIGHBOURS) if k not in seen]
                if not new:
                    continue
                points = anchor + np.array(new) @ basis
                for k, p, ok in zip(new, points, self._free(points) & self._drivable(at[key], points)):
                    if ok:
                        seen.add(k)
                        at[k] = p
                        nxt.append(k)
            level, hops = nxt, hops + 1
        return [at[k] for _, _, k in sorted(found)[:n]]

    def _free(self, points: np.ndarray) -> np.ndarray:
        """Which floor points ``(m, 2)`` a body stands on the gap clear of every solid, with nothing overhead."""
        r = self.radius_m
        over = np.all((self._overhead[None, :, 0] <= points[:, None] + r)
                      & (self._overhead[None, :, 1] >= points[:, None] - r), axis=2).any(axis=1)
        return (self._clearance.clearance(points) >= r + self._margin_m) & ~over

    def _drivable(self, a: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Which of the straight drives from ``a`` to ``points`` ``(m, 2)`` (one lattice step) a body clears."""
        k = math.ceil(self.spacing_m / RASTER_M) + 1
        samples = a + np.linspace(0.0, 1.0, k)[None, :, None] * (points - a)[:, None]
        return (self._clearance.clearance(samples.reshape(-1, 2)).reshape(len(points), k) >= self.radius_m).all(axis=1)
