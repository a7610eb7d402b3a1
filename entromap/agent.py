"""The robot's survey controller (paper Fig. 1 and Fig. 5): one agent per robot, with its own map.

A cycle, driven by the platform that owns the sensor:
integrate a batch V_{k+1} → choose the useful subset U_k and share S_k = (x_k, U_k)
→ integrate the batches R_k received from teammates → re-estimate (r̂, α̂), eq. (14)
→ select the next viewpoint, eq. (33), from the teammates' last announced (Y_s, r, α)
→ announce its own (Y_s, r, α).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from entromap.explore import ExploreParams, Teammate, Viewpoint, select_viewpoint
from entromap.explore.useful import DEFAULT_MAX_POINTS, DEFAULT_THRESHOLD_BITS, MeasurementBatch, select_useful
from entromap.geometry import outside_bodies
from entromap.map import VoxelMap
from entromap.messages import Message, ViewpointAnnouncement
from entromap.pose import Pose
from entromap.stereo import measured_visibility
from entromap.validate import integer, non_negative, positive


@dataclass(frozen=True)
class AgentParams:
    """The survey controller's own settings."""

    useful_threshold_bits: float = DEFAULT_THRESHOLD_BITS
    """A measurement is shared only if integrating it alone removes more than this many bits."""
    max_shared_points: int = DEFAULT_MAX_POINTS
    """At most this many measurements per shared batch U_k (the most informative)."""
    max_range_m: float = 4.0
    """Rays longer than this are truncated (stereo depth is unreliable beyond it)."""
    initial_r_m: float = 1.5
    """Visibility range r before the first batch has been measured, m."""
    initial_alpha_rad: float = 0.5
    """Visibility half-angle α before the first batch, rad."""
    teammate_margin_m: float = 0.05
    """Points within a teammate's body radius plus this margin are dropped."""
    patience: int = 3
    """Consecutive selections without a viewpoint before the robot is done. Under coordination
    an empty selection can be temporary: teammates may have announced every nearby frontier."""

    def __post_init__(self):
        non_negative("AgentParams.useful_threshold_bits", self.useful_threshold_bits)
        integer("AgentParams.max_shared_points", self.max_shared_points, 1)
        for name in ("max_range_m", "initial_r_m", "initial_alpha_rad"):
            positive(f"AgentParams.{name}", getattr(self, name))
        non_negative("AgentParams.teammate_margin_m", self.teammate_margin_m)
        integer("AgentParams.patience", self.patience, 1)


class SurveyController:
    """One robot's mapping and exploration software."""

    def __init__(self, robot_id: int, voxel_map: VoxelMap, body_radius: float,
                 strategy: str = "coordinated", explore: ExploreParams | None = None,
                 params: AgentParams | None = None):
        self.id = robot_id
        self.map = voxel_map
        self.body_radius = float(body_radius)
        self.strategy = strategy
        self.explore = explore or ExploreParams()
        self.params = params or AgentParams()
        self.r = self.params.initial_r_m
        self.alpha = self.params.initial_alpha_rad
        self.teammates: dict[int, Teammate] = {}
        self.idle = 0
        self.done = False

    # -- map updating ------------------------------------------------------------
    def integrate_batch(self, points: np.ndarray, sensor_pose: Pose) -> MeasurementBatch:
        """Integrate the robot's own batch V_{k+1}; return S_k, the share-worthy part of it."""
        pts = self.drop_teammate_points(points)
        origin = sensor_pose.position
        if len(pts) == 0:
            return MeasurementBatch(origin, pts)
        useful = select_useful(self.map, pts, origin, threshold_bits=self.params.useful_threshold_bits,
                               max_points=self.params.max_shared_points, max_range=self.params.max_range_m)
        self.map.integrate(pts, origin, max_range=self.params.max_range_m)
        self.r, self.alpha = measured_visibility(pts, origin, sensor_pose.heading())
        self.r = min(self.r, self.params.max_range_m)
        return MeasurementBatch(origin, pts[useful])

    def receive(self, message: Message) -> None:
        """Handle a teammate's message: integrate R_k, or note its announced viewpoint."""
        content = message.content
        if isinstance(content, ViewpointAnnouncement):
            self.teammates[message.sender] = Teammate(content.pose, content.r, content.alpha, content.body_radius)
        else:
            pts = self.drop_teammate_points(content.points)
            if len(pts):
                self.map.integrate(pts, content.origin, max_range=self.params.max_range_m)

    def drop_teammate_points(self, points: np.ndarray) -> np.ndarray:
        """Remove points inside a teammate's body (known from its announced pose)."""
        pts = np.asarray(points, dtype=np.float64)
        margin = self.params.teammate_margin_m
        bodies = [(m.pose.position[:2], m.body_radius + margin, m.pose.position[2] + margin)
                  for m in self.teammates.values()]
        return pts[outside_bodies(pts, bodies)]

    # -- exploration ------------------------------------------------------------
    def select_next(self, sensor_pose: Pose) -> tuple[Viewpoint | None, ViewpointAnnouncement | None]:
        """Select the next viewpoint, eq. (33), and the announcement (Y_s, r, α) to broadcast."""
        vp = select_viewpoint(self.map, sensor_pose, self.r, self.alpha, list(self.teammates.values()),
                              params=self.explore, strategy=self.strategy)
        if vp is None:
            self.idle += 1
            self.done = self.idle >= self.params.patience
            return None, None
        self.idle = 0
        return vp, ViewpointAnnouncement(vp.pose, self.r, self.alpha, self.body_radius)
