"""The host PC of the paper's Fig. 5: master controller and map collector.

The host supervises; it does not explore. Its master controller starts,
pauses, resumes and stops the mission; its map collector integrates every
batch any robot acquired into a team map, used for evaluation and export.
(The localization server is :class:`labsim.localization.LocalizationServer`;
visualization is :mod:`labsim.mission.plots`.)
"""
from __future__ import annotations

import threading

import numpy as np

from entromap.geometry import cut_at_swept_bodies, standing_sweeps, unpack_keys
from entromap.map import VoxelMap
from labsim.mission.redundancy import RedundancyTracker


class MasterController:
    """The mission's run state (``"ready"``, ``"running"``, ``"paused"``, ``"stopped"``); commands that
    make no sense in the current state raise ValueError."""

    def __init__(self):
        self.state = "ready"
        self.stop_reason: str | None = None
        self._not_paused = threading.Event()
        self._not_paused.set()

    def start(self) -> None:
        self._expect("ready", "start")
        self.state = "running"

    def pause(self) -> None:
        self._expect("running", "pause")
        self.state = "paused"
        self._not_paused.clear()

    def resume(self) -> None:
        self._expect("paused", "resume")
        self.state = "running"
        self._not_paused.set()

    def stop(self, reason: str) -> None:
        if self.state != "stopped":
            self.state, self.stop_reason = "stopped", reason
            self._not_paused.set()

    def wait_while_paused(self) -> None:
        """Block the mission while it is paused (another thread resumes or stops it)."""
        self._not_paused.wait()

    @property
    def running(self) -> bool:
        return self.state == "running"

    @property
    def active(self) -> bool:
        """Started and not stopped: running or paused."""
        return self.state in ("running", "paused")

    def _expect(self, state: str, command: str) -> None:
        if self.state != state:
            raise ValueError(f"cannot {command} a mission that is {self.state}")


class MapCollector:
    """The team map: every robot's batches, rays cut where they meet any robot's body (true poses)."""

    def __init__(self, voxel_map: VoxelMap, max_range: float, redundancy: RedundancyTracker | None = None,
                 slack_per_m2: float = 0.0):
        self.map = voxel_map
        self.max_range = max_range
        self.slack_per_m2 = slack_per_m2
        """The range noise allowed for at a body (:func:`~entromap.geometry.cut_at_swept_bodies`)."""
        self.initial_entropy = voxel_map.entropy()
        self.redundancy = redundancy
        """Told of every batch integrated with a robot and a time (:meth:`integrate`), if given."""

    def integrate(self, points: np.ndarray, origin: np.ndarray, bodies: list[tuple[np.ndarray, float, float]],
                  also=(), robot: int | None = None, time_s: float | None = None) -> None:
        """Integrate one batch; ``bodies`` are (xy centre, radius, top z) of every robot.

        The batch is traced once and the same scan also updates the collectors in ``also``. With
        ``robot`` and ``time_s`` (who acquired it, when) the :attr:`redundancy` tracker hears of it.
        """
        if len(points):
            ends, cut = cut_at_swept_bodies(points, origin, standing_sweeps(bodies), self.slack_per_m2)
            scan = self.map.scan(ends, origin, max_range=self.max_range, cut=cut)
            track = self.redundancy is not None and robot is not None
            centres = self.map.grid.centre(unpack_keys(scan.keys)) if track else None
            before = self.map.voxel_entropy(centres) if track else None
            for collector in (self, *also):
                collector.map.integrate_scan(scan)
            if track:
                self.redundancy.add(scan.keys, before - self.map.voxel_entropy(centres), robot, time_s)

    def entropy_fraction(self) -> float:
        return self.map.entropy() / self.initial_entropy
