"""The result of a selection: the next viewpoint Y_s = (x_s, a(l_s)) (paper eq. 33)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from entromap.navigation import Path
from entromap.pose import Pose


@dataclass(frozen=True)
class Viewpoint:
    """A selected viewpoint.

    Attributes
    ----------
    position : (3,) float64
        x_s = w(l_s), the centre of the selected voxel, m.
    gaze : (3,) float64
        Unit gaze on arrival p̂(l_s) in Γ (eq. 28).
    yaw : float
        Yaw of the gaze, rad.
    pose : Pose
        The sensor pose on arrival (what to announce as Y_s): the gaze's yaw,
        with the sensor's pitch and roll when Γ is level.
    utility : float
        The maximised argument of eq. (33).
    terms : dict
        ``gradient`` (eq. 27), ``lambda`` (29), ``rho`` (30), ``eta`` (31),
        ``cost`` (32) and, where the strategy has them, ``mutual_information``
        and ``visible_entropy`` (bits, eqs. 9 and 17).
    index : (3,) int64
        The voxel l_s.
    path : Path or None
        The way for the robot's base from where it stands to where it puts the
        sensor at x_s gazing along p̂: the planned path, or the straight segment
        (``ExploreParams.path``); None when the planner finds none.
    targets : (K,) int64 or None
        Packed keys of the unobserved voxels the viewpoint was chosen to see
        (:func:`entromap.explore.frontier.view_frontier`), None for the others.
    """

    position: np.ndarray
    gaze: np.ndarray
    yaw: float
    pose: Pose
    utility: float
    terms: dict = field(default_factory=dict)
    index: np.ndarray | None = None
    path: Path | None = None
    targets: np.ndarray | None = None
