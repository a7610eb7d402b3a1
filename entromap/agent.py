"""The robot's survey controller (paper Fig. 1 and Fig. 5): one agent per robot, with its own map.

A cycle, driven by the platform that owns the sensor:
read the teammates' messages (their announced (Y_s, r, α) and positions, and
their batches R_k) → integrate a batch V_{k+1} (rays cut where they meet a
teammate's body) → choose the useful subset U_k and share S_k = (x_k, U_k)
→ re-estimate (r̂, α̂), eq. (14) → select the next viewpoint, eq. (33), and the
path there → announce its own (Y_s, r, α) and where it stands.

When the strategy finds nothing, the robot goes where it can see the 3-D
frontier; a frontier voxel it went to see twice and still has not observed
(out of the camera's real field, say) is left out from then on, as
explore_lite blacklists a goal it cannot reach. A robot with no view of the
frontier left is *done*; it keeps reading
its teammates' batches, so its map never freezes, and it is no longer done
as soon as a selection finds something to do.
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from entromap.body import RobotBody
from entromap.explore import ExploreParams, Teammate, Viewpoint, select_viewpoint
from entromap.explore.context import TEAM_TERMS
from entromap.explore.counterfactual import Counterfactual, compare_alone
from entromap.explore.planner import robot_planner
from entromap.explore.selection import DEFAULT_STRATEGY
from entromap.explore.trace import SelectionTrace
from entromap.explore.useful import DEFAULT_MAX_POINTS, DEFAULT_THRESHOLD_BITS, MeasurementBatch, select_useful
from entromap.explore.viewpoint_factory import ViewpointFactory
from entromap.geometry import cut_at_swept_bodies, sweep_table
from entromap.map import VoxelMap
from entromap.navigation import Obstacle
from entromap.navigation.echoes import EchoMemory
from entromap.messages import Message, ViewpointAnnouncement, WayRequest
from entromap.pose import Pose
from entromap.visibility_estimate import measured_visibility
from entromap.validate import check_instance, integer, non_negative, positive


FALLBACK_TRIES = 2
"""Visits after which a frontier voxel the robot went to see and did not is left out."""
STEP_ASIDE_M = 3.0
"""Farthest a robot with nothing left to see steps, m, to leave a way a teammate asked it to keep clear of."""


class Attempt(NamedTuple):
    """One rung of :meth:`SurveyController._retry_ladder`."""

    forget_memory: bool
    """Select without the sonar memory's obstacles."""
    avoid_teammates: bool
    """Teammates' bodies and routes are obstacles to the planner."""
    explore: ExploreParams
    """The selection's parameters (the planner's margin, the obstacle rule)."""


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
    """Rays are cut where they come within a teammate's body radius plus this margin."""
    range_noise_per_m2: float = 0.02
    """The sensor's range noise, σ(z) = this × z², m: the Scout's stereo head (fx 138.6 px, 0.09 m
    baseline) erring by 0.25 px of disparity, σ_d / (fx·B)."""
    teammate_margin_sigmas: float = 2.0
    """A ray is cut at a teammate's body also when its end falls short of it by up to this many σ(z): a
    return off the body's near side that the noise put in front of it."""
    make_way_s: float = 20.0
    """For how long, simulated s, a robot keeps its base off the way a teammate asked it to keep clear
    of (:meth:`SurveyController.way_blocked`); 0: it never asks, nor makes way."""

    def __post_init__(self):
        non_negative("AgentParams.useful_threshold_bits", self.useful_threshold_bits)
        integer("AgentParams.max_shared_points", self.max_shared_points, 1)
        for name in ("max_range_m", "initial_r_m", "initial_alpha_rad"):
            positive(f"AgentParams.{name}", getattr(self, name))
        for name in ("teammate_margin_m", "range_noise_per_m2", "teammate_margin_sigmas"):
            non_negative(f"AgentParams.{name}", getattr(self, name))
        non_negative("AgentParams.make_way_s", self.make_way_s)

    @property
    def teammate_slack_per_m2(self) -> float:
        """The noise allowed for at a teammate's body, as :func:`~entromap.geometry.cut_at_swept_bodies`
        takes it: ``teammate_margin_sigmas`` σ(z) per z²."""
        return self.teammate_margin_sigmas * self.range_noise_per_m2


class SurveyController:
    """One robot's mapping and exploration software."""

    def __init__(self, robot_id: int, voxel_map: VoxelMap, body: RobotBody,
                 strategy: str = DEFAULT_STRATEGY, explore: ExploreParams | None = None,
                 params: AgentParams | None = None):
        check_instance("body", body, RobotBody)
        self.id = robot_id
        self.map = voxel_map
        self.body = body
        self.strategy = strategy
        self.explore = explore or ExploreParams()
        self.params = params or AgentParams()
        self.r = self.params.initial_r_m
        self.alpha = self.params.initial_alpha_rad
        self.teammates: dict[int, Teammate] = {}
        self.ways: dict[int, tuple[float, np.ndarray, float]] = {}
        """The ways teammates asked this robot to keep clear of: sender -> (time, route (K, 2), body radius)."""
        self.echoes = EchoMemory(body.radius_m, voxel_map.voxel_size)
        """Where the sonars stopped the platform (:mod:`entromap.navigation.echoes`)."""
        self.unseeable: set[int] = set()
        self._tries: dict[int, int] = {}
        self._aimed_at = np.empty(0, dtype=np.int64)
        self._route: list = []      # where the body stands and drives to: (x, y) base positions, m
        self.done = False
        self.coordination: Counterfactual | None = None
        """The last selection against the choice made without teammates (:meth:`select_next` with
        ``compare``); None when it chose nothing or knew no teammate (the two are then one)."""

    # -- state -------------------------------------------------------------------
    def state_dict(self) -> dict:
        """What the controller knows beyond its map, as JSON-able values (:meth:`load_state_dict`)."""
        return {"r": self.r, "alpha": self.alpha, "done": self.done,
                "teammates": [[j, [*m.pose.position.tolist(), m.pose.yaw, m.pose.pitch, m.pose.roll], m.r, m.alpha,
                               m.body_radius, m.position.tolist()] for j, m in self.teammates.items()],
                "obstacles": [[*o.xy, o.radius_m] for o in self.obstacles], "stops": self.echoes.stops,
                "unseeable": sorted(self.unseeable), "tries": [[k, v] for k, v in self._tries.items()],
                "aimed_at": self._aimed_at.tolist(), "route": [list(p) for p in self._route],
                "ways": [[j, t, route.tolist(), radius] for j, (t, route, radius) in self.ways.items()]}

    def load_state_dict(self, s: dict) -> None:
        """Take back a :meth:`state_dict`."""
        self.r, self.alpha, self.done = float(s["r"]), float(s["alpha"]), bool(s["done"])
        self.teammates = {int(j): Teammate(Pose(np.array(p[:3]), *p[3:]), r, alpha, radius, np.array(xy))
                          for j, p, r, alpha, radius, xy in s["teammates"]}
        self.obstacles = [Obstacle((float(x), float(y)), float(r)) for x, y, r in s["obstacles"]]
        self.echoes.stops = [[float(x), float(y), int(n)] for x, y, n in s["stops"]]
        self.unseeable = {int(k) for k in s["unseeable"]}
        self._tries = {int(k): int(v) for k, v in s["tries"]}
        self._aimed_at = np.array(s["aimed_at"], dtype=np.int64)
        self._route = [(float(x), float(y)) for x, y in s["route"]]
        self.ways = {int(j): (float(t), np.array(route, dtype=np.float64).reshape(-1, 2), float(radius))
                     for j, t, route, radius in s.get("ways", [])}

    # -- map updating ------------------------------------------------------------
    def integrate_batch(self, points: np.ndarray, sensor_pose: Pose) -> MeasurementBatch:
        """Integrate the robot's own batch V_{k+1}; return S_k, the share-worthy part of it (rays that
        end on the world, not on a teammate)."""
        origin = sensor_pose.position
        ends, cut = self.cut_at_team_bodies(points, origin)
        pts = ends[~cut]
        useful = select_useful(self.map, pts, origin, threshold_bits=self.params.useful_threshold_bits,
                               max_points=self.params.max_shared_points, max_range=self.params.max_range_m)
        if len(ends):
            self.map.integrate(ends, origin, max_range=self.params.max_range_m, cut=cut)
        if len(pts):
            self.r, self.alpha = measured_visibility(pts, origin, sensor_pose.heading())
            self.r = min(self.r, self.params.max_range_m)
        return MeasurementBatch(origin, pts[useful])

    def receive(self, message: Message) -> None:
        """Handle a teammate's message: integrate R_k, or note its announced viewpoint."""
        self.receive_all([message])

    def receive_all(self, messages: Iterable[Message]) -> None:
        """Handle teammates' messages in turn, as :meth:`receive` one after another would; their
        batches R_k go into the map together, in one update (:meth:`VoxelMap.integrate_scans`)."""
        scans, sweeps = [], None
        for message in messages:
            content = message.content
            if isinstance(content, ViewpointAnnouncement):
                self.teammates[message.sender] = Teammate(content.pose, content.r, content.alpha,
                                                          content.body_radius, np.asarray(content.position))
                sweeps = None
            elif isinstance(content, WayRequest):
                if self.params.make_way_s > 0:
                    self.ways[message.sender] = (message.time, content.route, content.body_radius)
            elif len(content.points):
                # cut at the bodies known as it arrives, as one receive after another would
                sweeps = sweep_table(self.team_sweeps()) if sweeps is None else sweeps
                ends, cut = cut_at_swept_bodies(content.points, content.origin, sweeps, self.params.teammate_slack_per_m2)
                scans.append(self.map.shared_scan(ends, content.origin, max_range=self.params.max_range_m, cut=cut))
        self.map.integrate_scans(scans)

    def cut_at_team_bodies(self, points: np.ndarray, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rays from ``origin`` cut where they meet the team's bodies, which would stay in the map as
        obstacles where nothing stands once the robots move on; the free evidence before them is kept.
        The bodies: a teammate's anywhere from where it stood as it announced to where its announced
        viewpoint puts its base (up to its sensor), and the robot's own along the path it is driving
        (a teammate's scan of it). Returns the rays' ends and which were cut."""
        return cut_at_swept_bodies(points, origin, self.team_sweeps(), self.params.teammate_slack_per_m2)

    def team_sweeps(self) -> list:
        """The bodies of :meth:`cut_at_team_bodies`, as :func:`~entromap.geometry.cut_at_swept_bodies` takes them."""
        margin = self.params.teammate_margin_m
        sweeps = [(m.position, self.body.base_of(m.pose.position, m.pose.yaw), m.body_radius + margin,
                   m.pose.position[2] + margin) for m in self.teammates.values()]
        legs = list(zip(self._route[:-1], self._route[1:])) or [(p, p) for p in self._route]
        return sweeps + [(a, b, self.body.radius_m + margin, self.body.height_m + margin) for a, b in legs]

    def standing(self, sensor_pose: Pose) -> ViewpointAnnouncement:
        """The announcement of a robot staying where it stands, its sensor at ``sensor_pose``: as it
        becomes done, and as the mission starts, before its first selection (robots waiting their
        turn at an entrance are bodies their teammates' scans and planners must know of)."""
        base = self.body.base_of(sensor_pose.position, sensor_pose.yaw)[:2]
        return ViewpointAnnouncement(sensor_pose, self.r, self.alpha, self.body.radius_m,
                                     (float(base[0]), float(base[1])))

    def way_blocked(self) -> WayRequest | None:
        """The request to send when a teammate's body stopped the platform before it moved: keep clear
        of the route it is on (None when it asks nothing: ``make_way_s`` is 0). A teammate exploring
        where it stands, in a doorway say, would otherwise hold it there, cycle after cycle."""
        if self.params.make_way_s <= 0 or len(self._route) < 2:
            return None
        return WayRequest(np.array(self._route, dtype=np.float64), self.body.radius_m)

    def _kept_clear(self, time_s: float | None) -> list:
        """The teammates' ways still to keep clear of at ``time_s`` (all when None), as the planner's
        ``keep_clear``: the base keeps both bodies and the planner's margin apart."""
        if time_s is not None:
            self.ways = {j: w for j, w in self.ways.items() if time_s - w[0] <= self.params.make_way_s}
        return [(route, radius + self.body.radius_m + self.explore.standoff_m)
                for _, route, radius in self.ways.values()]

    @property
    def obstacles(self) -> list[Obstacle]:
        """The sonar memory's discs, which the planner keeps the base off."""
        return self.echoes.obstacles

    @obstacles.setter
    def obstacles(self, discs: list[Obstacle]) -> None:
        self.echoes.obstacles = discs

    def note_obstacle(self, xy, stopped_at=None) -> None:
        """Remember where the platform's sonars stopped a drive (:meth:`EchoMemory.note`): the planner
        avoids it from then on (an obstacle the camera has not mapped, a table leg thinner than a voxel,
        say); ``stopped_at``, where the base stopped, (x, y) m."""
        self.echoes.note(xy, stopped_at)

    def _compare_alone(self, vp: Viewpoint, sensor_pose: Pose, attempt: Attempt, keep_clear, trace) -> None:
        """:attr:`coordination`: ``vp``, chosen on rung ``attempt``, against the choice made there without
        teammates (with a ``trace``, the terms that changed it too, recorded in it)."""
        self.coordination = compare_alone(vp, lambda terms: self._select(sensor_pose, attempt, terms, keep_clear=keep_clear),
                                          self.map.voxel_size, self.explore.gaze_directions, attribute=trace is not None)
        if trace is not None:
            trace.compare(self.coordination)

    def _step_aside(self, sensor_pose: Pose, here: np.ndarray, keep_clear) -> Viewpoint | None:
        """Where a robot with nothing left to see goes when it stands on a way a teammate asked it to keep
        clear of: the spot off every such way nearest along its own way there, within
        :data:`STEP_ASIDE_M`, gazing as it does (None when it stands on none, or no such spot is in
        reach). Standing there done, it would hold the teammate back until the request lapses, and
        again at the next."""
        planner = robot_planner(self.map, sensor_pose, self.explore, self.body, list(self.teammates.values()),
                                self.obstacles, True, TEAM_TERMS, keep_clear=keep_clear)
        field = planner.path_field
        if np.isfinite(field.distance_to(np.reshape(here, (1, 2)))[0]):
            return None                                             # its spot is on no way
        grid = field.grid        # its passable cells within STEP_ASIDE_M, from the window round it, not the floor
        lo = np.maximum(np.floor((here - STEP_ASIDE_M) / grid.cell_m).astype(np.int64) - grid.lo, 0)
        hi = np.minimum(np.ceil((here + STEP_ASIDE_M) / grid.cell_m).astype(np.int64) - grid.lo + 1, grid.shape)
        spots = (np.argwhere(np.isfinite(grid.cost[lo[0]:hi[0], lo[1]:hi[1]])) + lo + grid.lo + 0.5) * grid.cell_m
        spots = spots[np.hypot(*(spots - here).T) <= STEP_ASIDE_M]
        distance = field.distance_to(spots)
        if not np.isfinite(distance).any():
            return None
        make = ViewpointFactory(sensor_pose, here, self.body, self.explore.plane, "planned", planner, self.map.grid)
        vp = make.from_base(spots[int(np.argmin(distance))], sensor_pose.heading(), 0.0, {"step_aside": 1.0})
        return vp if vp.path is not None else None

    def _refused(self, here: np.ndarray, vp: Viewpoint) -> bool:
        """Whether the way to ``vp`` from ``here`` (the base, x, y m) goes where the sonars just stopped
        the platform short, and would again (:meth:`EchoMemory.refused`, for echoes beside the body)."""
        beside = self.body.radius_m + self.explore.standoff_m + self.map.voxel_size
        return self.echoes.refused(here, vp.path.waypoints[1:], beside)

    def _note_unseen(self) -> None:
        """Count the voxels the last fallback went to see that are still unobserved; give up on a
        voxel at its second miss."""
        if len(self._aimed_at) == 0:
            return
        missed = self._aimed_at[~self.map.holds(self._aimed_at)]
        for key in missed.tolist():
            self._tries[key] = self._tries.get(key, 0) + 1
            if self._tries[key] >= FALLBACK_TRIES:
                self.unseeable.add(key)
        self._aimed_at = np.empty(0, dtype=np.int64)

    # -- exploration ------------------------------------------------------------
    def _retry_ladder(self) -> list[Attempt]:
        """The selections a robot tries in turn until one finds a way, each less cautious.

        What blocks a robot may be the planner's obstacles rather than the map: what the sonars
        stopped it at (stale, or misplaced), teammates in the way (they will move; the platform
        stops short of one still there), or a gap the body fits through but not with the planner's
        margin (``standoff_m = 0``; the platform stops where the body does not fit). One noisy return
        low in the body's band may close the one gap out where the camera never looks again, so one
        rung lets only voxels of two returns obstruct (were something there, the sonars stop the
        platform and the memory keeps it).
        """
        plain, tight = self.explore, replace(self.explore, standoff_m=0.0)
        return [Attempt(forget_memory=False, avoid_teammates=True, explore=plain),
                Attempt(forget_memory=True, avoid_teammates=True, explore=plain),
                Attempt(forget_memory=True, avoid_teammates=False, explore=plain),
                Attempt(forget_memory=False, avoid_teammates=False, explore=tight),
                Attempt(forget_memory=False, avoid_teammates=False, explore=replace(tight, obstacle_returns=2)),
                Attempt(forget_memory=True, avoid_teammates=False, explore=tight)]

    def _selection_of(self, attempt: Attempt) -> tuple:
        """What a rung's selection depends on beyond the map and the pose: two rungs alike in it choose
        alike (the obstacles it plans round, whether teammates' bodies are among them, the parameters)."""
        obstacles = () if attempt.forget_memory else tuple(self.obstacles)
        return obstacles, attempt.avoid_teammates and bool(self.teammates), attempt.explore

    def _select(self, sensor_pose: Pose, attempt: Attempt, team_terms=TEAM_TERMS,
                trace: SelectionTrace | None = None, keep_clear=()) -> Viewpoint | None:
        """One selection with the settings of ``attempt`` (a rung of :meth:`_retry_ladder`); the
        teammates seen only by ``team_terms`` (None: without teammates, as
        :mod:`entromap.explore.counterfactual` replays it); its base off the ways ``keep_clear``
        (:meth:`_kept_clear`), with teammates or without, as it stays off its sonars' obstacles: making
        way is the platform's courtesy, not a term of the view's score."""
        forget, avoid, explore = attempt
        teammates = [] if team_terms is None else list(self.teammates.values())
        team_terms = () if team_terms is None else team_terms
        planner = robot_planner(self.map, sensor_pose, explore, self.body, teammates,
                                [] if forget else self.obstacles, avoid, team_terms, keep_clear=keep_clear)
        vp = select_viewpoint(self.map, sensor_pose, self.r, self.alpha, teammates, params=explore,
                              strategy=self.strategy, body=self.body, ignore=self.unseeable,
                              sensor_range=self.params.max_range_m, trace=trace, team_terms=team_terms, planner=planner)
        return vp if vp is not None and vp.path is not None else None

    def select_next(self, sensor_pose: Pose, trace: SelectionTrace | None = None, compare: bool = False,
                    time_s: float | None = None) -> tuple[Viewpoint | None, ViewpointAnnouncement | None]:
        """Select the next viewpoint (eq. 33, or a view of the frontier) with the path there, and the
        announcement to broadcast. When nothing is left to reach, :attr:`done`, no viewpoint, and (once,
        as it becomes done) an announcement of where it stays, for its teammates' planners.

        Nowhere to go may come of the planner's obstacles rather than the map, so when the plain
        selection finds nothing a robot climbs :meth:`_retry_ladder`. Without the sonar memory it
        may not choose a spot its sonars just refused, nor, once they refused it twice, a way past
        it (:meth:`_refused`): it would choose it again, cycle after cycle. ``trace`` is filled with
        the last of those selections (:mod:`entromap.explore.trace`). With ``compare`` (or a
        ``trace``), a choice made knowing teammates is replayed without them (:attr:`coordination`;
        with a trace, the terms that changed it too, :mod:`entromap.explore.counterfactual`);
        nothing else changes. The base stops on no way a teammate asked it to keep clear of within
        ``make_way_s`` before ``time_s`` (simulated s; None: every way asked so far).
        """
        self._note_unseen()
        keep_clear = self._kept_clear(time_s)
        here = self.body.base_of(sensor_pose.position, sensor_pose.yaw)[:2]
        tried = set()
        for attempt in self._retry_ladder():
            forget, selection = attempt.forget_memory, self._selection_of(attempt)
            if selection in tried:
                continue        # the same selection as a rung that found nothing (no memory to forget, say)
            tried.add(selection)
            vp = self._select(sensor_pose, attempt, trace=trace, keep_clear=keep_clear)
            if vp is not None:
                if not (forget and self._refused(here, vp)):
                    if forget:
                        self.obstacles = []
                    break
                if trace is not None:
                    trace.refuse()
            vp = None
        aside = self._step_aside(sensor_pose, here, keep_clear) if vp is None and keep_clear else None
        was_done, self.done = self.done, vp is None and aside is None
        self.coordination = None
        if (compare or trace is not None) and vp is not None and self.teammates:
            self._compare_alone(vp, sensor_pose, attempt, keep_clear, trace)
        vp = vp or aside
        at = (float(here[0]), float(here[1]))
        self._route = [at] if self.done else [at, *map(tuple, vp.path.waypoints[1:].tolist())]
        if self.done:
            return None, (None if was_done else self.standing(sensor_pose))
        if vp.targets is not None:
            self._aimed_at = vp.targets
        return vp, ViewpointAnnouncement(vp.pose, self.r, self.alpha, self.body.radius_m, at)
