"""The sonar memory: where the platform's sonars stopped a drive, as discs the planner keeps off, and the
ways the platform would refuse again.

The camera misses what is thinner than a voxel (a table leg) and what it has not looked at yet; the
Scout's sonars stop the platform short of it. A robot that forgot would choose the same way again,
cycle after cycle, so each echo becomes an :class:`~entromap.navigation.Obstacle` and counts how often it
stopped the platform.
"""
from __future__ import annotations

import numpy as np

from entromap.geometry import distance_to_segment
from entromap.navigation.traversability import Obstacle

APPROACH_TOLERANCE_M = 1e-6
"""How much nearer a sonar echo than where the platform stopped a way may pass and not count as nearer."""
ECHO_TRIES = 2
"""Stops at one sonar echo after which no way past it is taken without the sonar memory."""


class EchoMemory:
    """The echoes that stopped a platform of body radius ``body_radius_m`` (m), told apart to within half
    of ``voxel_size`` (m): :attr:`obstacles` for its planner, and how often each stopped it."""

    def __init__(self, body_radius_m: float, voxel_size: float):
        self.body_radius_m, self.voxel_size = float(body_radius_m), float(voxel_size)
        self.obstacles: list[Obstacle] = []
        self.stops: list = []       # [x, y, stops]: kept when the obstacles are forgotten

    def note(self, xy, stopped_at=None) -> None:
        """Remember the echo at ``xy`` (x, y) m. With ``stopped_at``, the base position (x, y) where the
        platform stopped, the disc grows to reach the body's edge there: the sonars keep the body
        farther from what lies ahead than the planner's margin does, so a smaller disc would let the
        planner choose, again and again, a spot the platform refuses to drive to (squeezing, with no
        margin, still gets as near as it stopped)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(2)
        radius = 0.5 * self.voxel_size
        if stopped_at is not None:
            gap = float(np.hypot(*(xy - np.asarray(stopped_at, dtype=np.float64).reshape(2))))
            radius = max(radius, gap - self.body_radius_m)
        seen = [e for e in self.stops if self.same_echo(xy, e[:2])]
        if seen:
            seen[0][2] += 1
        else:
            self.stops.append([float(xy[0]), float(xy[1]), 1])
        near = [k for k, o in enumerate(self.obstacles) if self.same_echo(xy, o.xy)]
        if near:
            k = near[0]
            self.obstacles[k] = Obstacle(self.obstacles[k].xy, max(radius, self.obstacles[k].radius_m))
        else:
            self.obstacles.append(Obstacle((float(xy[0]), float(xy[1])), radius))

    def refused(self, here, waypoints, beside_m: float) -> bool:
        """Whether the way from ``here`` (the base, x, y m) through ``waypoints`` (K, 2) takes the base
        nearer an echo within ``beside_m`` of the body than the platform was stopped (than the echo's disc
        lets the planner go with no margin, or than the base stands now, if nearer): where the platform
        just stopped it short, and would again. Past an echo that stopped the platform fewer than
        :data:`ECHO_TRIES` times only the goal counts: the disc is wider than what stopped the platform
        head-on, so a way past it sideways may well be clear."""
        here = np.asarray(here, dtype=np.float64)
        way = np.vstack([here, np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)])
        for o in self.obstacles:
            now = float(np.hypot(*(here - o.xy)))
            if now - o.radius_m > beside_m:
                continue
            legs = list(zip(way[:-1], way[1:])) if self.stops_at(o.xy) >= ECHO_TRIES else [(way[-1], way[-1])]
            nearest = min((float(distance_to_segment(np.reshape(o.xy, (1, 2)), a, b)[0]) for a, b in legs),
                          default=now)
            if nearest < min(now, o.radius_m + self.body_radius_m) - APPROACH_TOLERANCE_M:
                return True
        return False

    def stops_at(self, xy) -> int:
        """How often the sonars stopped the platform at the echo ``xy``."""
        return max((int(n) for x, y, n in self.stops if self.same_echo(xy, (x, y))), default=0)

    def same_echo(self, a, b) -> bool:
        """Whether two echo positions (x, y) lie within half a voxel: one echo, ranged twice."""
        return bool(np.hypot(a[0] - b[0], a[1] - b[1]) <= 0.5 * self.voxel_size)
