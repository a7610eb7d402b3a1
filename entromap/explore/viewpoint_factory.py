"""How a selection's choice becomes a :class:`~entromap.explore.viewpoint.Viewpoint`: the sensor pose on
arrival and the base's way there."""
from __future__ import annotations

import time

import numpy as np

from entromap.body import RobotBody
from entromap.explore.frozen import Frozen
from entromap.explore.planner import Planner
from entromap.explore.viewpoint import Viewpoint
from entromap.navigation import Path
from entromap.pose import Pose


class ViewpointFactory(Frozen):
    """Viewpoints of the robot of ``body`` whose sensor is at ``pose`` and whose base stands at ``base`` (2,),
    its motion plane Γ ``plane`` (``"level"`` or ``"sensor"``), its way there ``path`` (``"planned"`` by
    ``planner``, or ``"straight"``)."""

    def __init__(self, pose: Pose, base, body: RobotBody, plane: str, path: str, planner: Planner, grid):
        self._set(pose=pose, base=base, body=body, plane=plane, path=path, planner=planner, grid=grid)

    def at(self, position, gaze, utility: float, terms: dict, index, targets=None) -> Viewpoint:
        """The Viewpoint with the sensor at ``position`` (3,) gazing along unit ``gaze`` (3,), in voxel ``index``."""
        # the base as the selection's goals put it (SelectionContext.base_goals), to the last bit: one
        # rounded otherwise can fall in the next cell, where the way the selection found does not lead
        base = self.body.base_from_sensor(np.reshape(position[:2], (1, 2)), np.reshape(gaze[:2], (1, 2)))[0]
        return self._viewpoint(position, gaze, utility, terms, index, base, targets)

    def from_base(self, base, gaze, utility: float, terms: dict, targets=None) -> Viewpoint:
        """The Viewpoint of the base standing at ``base`` (2,) with its sensor (at its current height)
        gazing along ``gaze`` (3,), in Γ."""
        gaze = np.asarray(gaze, dtype=np.float64) / np.linalg.norm(gaze)
        position = np.append(np.asarray(base, dtype=np.float64) + self.body.sensor_forward_m * gaze[:2],
                             self.pose.position[2])
        index = self.grid.index(position[None])[0]
        return self._viewpoint(position, gaze, utility, terms, index, np.asarray(base, dtype=np.float64), targets)

    def _viewpoint(self, position, gaze, utility, terms, index, base, targets) -> Viewpoint:
        yaw = float(np.arctan2(gaze[1], gaze[0]))
        if self.plane == "level":
            pose = Pose(position, yaw, self.pose.pitch, self.pose.roll)
        else:
            pose = Pose(position, yaw, float(-np.arcsin(np.clip(gaze[2], -1, 1))), self.pose.roll)
        t0 = time.perf_counter()
        path = self.path_to(base)
        terms = dict(terms)
        if self.path == "planned":      # the grid, the costs and this path, for the mission summary
            terms["planning_ms"] = 1000 * (self.planner.profiler.seconds("path_field") + time.perf_counter() - t0)
        return Viewpoint(position, gaze, yaw, pose, float(utility), terms, index, path, targets)

    def path_to(self, goal) -> Path | None:
        """The base's way from where it stands to ``goal`` (2,): planned, or straight on ``"straight"``."""
        if self.path == "planned":
            return self.planner.path_field.path_to(goal)
        return Path(np.stack([self.base, goal]), float(np.linalg.norm(goal - self.base)))
