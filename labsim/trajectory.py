"""Where a robot's base is at every simulated time: keyframes, linear between them.

The platform turns in place and drives straight legs, so its pose is linear in
time between keyframes (yaw unwrapped, so a turn interpolates the short way it
was made). Before the first keyframe the robot is at it; after the last, it
stays there.
"""
from __future__ import annotations

import bisect
import math

import numpy as np


class Trajectory:
    """Keyframes (t, x, y, yaw) of one robot's base, in time order."""

    def __init__(self, t0: float, base_pose: tuple[float, float, float]):
        self._t = [float(t0)]
        self._xyz = [(float(base_pose[0]), float(base_pose[1]), float(base_pose[2]))]
        self._arrays = self._waypoints = None    # what the keyframes give, kept until the next one

    @classmethod
    def from_keyframes(cls, keyframes) -> "Trajectory":
        """The trajectory of :meth:`keyframes` rows (t, x, y, unwrapped yaw), exactly as it was."""
        rows = np.asarray(keyframes, dtype=np.float64).reshape(-1, 4)
        if len(rows) == 0 or not np.isfinite(rows).all() or np.any(np.diff(rows[:, 0]) < 0):
            raise ValueError("keyframes must be finite (t, x, y, yaw) rows in time order, at least one")
        out = cls(rows[0, 0], rows[0, 1:])
        out._t = rows[:, 0].tolist()
        out._xyz = [tuple(r) for r in rows[:, 1:].tolist()]
        out._arrays = out._waypoints = None
        return out

    def keyframes(self) -> np.ndarray:
        """(K, 4) rows (t, x, y, yaw), yaw unwrapped as the turns were made."""
        return np.column_stack([self._t, np.asarray(self._xyz).reshape(-1, 3)])

    @property
    def end_time(self) -> float:
        return self._t[-1]

    @property
    def end_pose(self) -> tuple[float, float, float]:
        x, y, yaw = self._xyz[-1]
        return x, y, math.remainder(yaw, 2 * math.pi)

    def append(self, t: float, x: float, y: float, yaw: float) -> None:
        """Add a keyframe at ``t`` (not before the last); ``yaw`` is reached by the shorter turn."""
        t = float(t)
        if t < self._t[-1]:
            raise ValueError(f"keyframe at {t} s precedes the last one at {self._t[-1]} s")
        last = self._xyz[-1][2]
        self._t.append(t)
        self._xyz.append((float(x), float(y), last + math.remainder(float(yaw) - last, 2 * math.pi)))
        self._arrays = self._waypoints = None

    def poses_at(self, times) -> np.ndarray:
        """(x, y, yaw) (N, 3) at simulated ``times`` (N,), yaw wrapped to [-π, π]."""
        times = np.asarray(times, dtype=np.float64).reshape(-1)
        if self._arrays is None:             # every robot is placed after every cycle: not rebuilt each time
            self._arrays = np.asarray(self._t), np.asarray(self._xyz)
        t, xyz = self._arrays
        out = np.stack([np.interp(times, t, xyz[:, k]) for k in range(3)], axis=1)
        out[:, 2] = np.remainder(out[:, 2] + np.pi, 2 * np.pi) - np.pi
        return out

    def pose_at(self, time_s: float) -> tuple[float, float, float]:
        x, y, yaw = self.poses_at([time_s])[0]
        return float(x), float(y), float(yaw)

    def positions_after(self, time_s: float) -> np.ndarray:
        """(K, 2): the position at ``time_s`` and every keyframe's after it, the way the robot goes from
        then on (it stays at the last)."""
        later = [xyz[:2] for t, xyz in zip(self._t, self._xyz) if t > time_s]
        return np.array([self.pose_at(time_s)[:2], *later], dtype=np.float64)

    def waypoints(self) -> list[tuple[float, float, float]]:
        """(t, x, y) of every keyframe where the position changes, the first included."""
        return list(self._changes()[0])

    def waypoints_until(self, time_s: float) -> list[tuple[float, float, float]]:
        """:meth:`waypoints` up to ``time_s``, inclusive: the path so far (an observer's, after every cycle)."""
        changes, times = self._changes()
        return changes[:bisect.bisect_right(times, time_s)]

    def _changes(self) -> tuple[list, list]:
        if self._waypoints is None:
            out = [(self._t[0], *self._xyz[0][:2])]
            for t, (x, y, _) in zip(self._t[1:], self._xyz[1:]):
                if (x, y) != out[-1][1:]:
                    out.append((t, x, y))
            self._waypoints = out, [w[0] for w in out]
        return self._waypoints
