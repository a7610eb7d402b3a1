"""What a selection strategy works from: one robot's map around it, its candidates and its team.

A :class:`SelectionContext` composes the parts of one robot's selection problem, as explore_lite's
``Explore`` composes its frontier search and its costmap client: the map's arrays over the region
the selection can touch (:class:`~entromap.explore.region.Region`), the candidates and their entropy gradient
(:class:`~entromap.explore.candidates.Neighbourhood`), the planner its caller built
(:class:`~entromap.explore.planner.Planner`), the candidates' views
(:class:`~entromap.explore.views.Views`), the teammates over the region
(:class:`~entromap.explore.team_region.TeamRegion`) and the viewpoints it makes
(:class:`~entromap.explore.viewpoint_factory.ViewpointFactory`). It computes each term of
eqs. (24)-(32) on demand and caches what the terms share; nothing is assigned into it from outside
(:class:`~entromap.explore.frozen.Frozen`). Strategies (:mod:`entromap.explore.selection`) compose
these terms.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from entromap.body import RobotBody
from entromap.explore.candidates import Neighbourhood
from entromap.explore.cost import cost_factor
from entromap.explore.frozen import Frozen, Part
from entromap.explore.interference import non_interference
from entromap.explore.params import ExploreParams
from entromap.explore.plane import plane_axes
from entromap.explore.planner import NAVIGATION_PARAMS, Planner, robot_planner
from entromap.explore.profile import timed
from entromap.explore.reachability import reachability, swept_maxima
from entromap.explore.region import Region, grown_box
from entromap.explore.team import body_centre, body_layers
from entromap.explore.team_region import TEAM_TERMS, TeamRegion, check_team
from entromap.explore.trace import SelectionTrace
from entromap.explore.viewpoint import Viewpoint
from entromap.explore.viewpoint_factory import ViewpointFactory
from entromap.explore.views import Views, camera_fields, gaze_ring
from entromap.explore.visibility import check_visibility
from entromap.navigation import PathField
from entromap.pose import Pose
from entromap.validate import check_instance, positive


def unit_gazes(gaze, n: int) -> np.ndarray:
    """``gaze`` as ``n`` unit directions (n, 3); an error names a wrong shape, a non-finite or a zero one."""
    gaze = np.asarray(gaze, dtype=np.float64)
    if gaze.shape != (n, 3) or not np.all(np.isfinite(gaze)):
        raise ValueError(f"gaze must be a finite ({n}, 3) array, one per candidate, got shape {gaze.shape}")
    norm = np.linalg.norm(gaze, axis=1, keepdims=True)
    if np.any(norm == 0):
        raise ValueError("gaze directions must be non-zero")
    return gaze / norm


class SelectionContext(Frozen):
    """One robot's selection problem: map, pose, visibility, teammates and parameters.

    Parameters
    ----------
    m : entromap.VoxelMap
        The robot's map.
    pose : Pose
        Its current sensor pose Y.
    r, alpha : float
        Its visibility parameters (m, rad).
    teammates : sequence of Teammate
        The other robots' last announced viewpoints.
    params : ExploreParams, optional
    search_radius : float, optional
        Radius of the candidate neighbourhood, m: r by default (eq. 24), more
        for strategies that look for targets beyond the range (the frontier
        baselines). Views, the cost (eq. 32) and η (eq. 31) keep using r.
    search_box : (lo, hi) int arrays, optional
        An index box (``hi`` exclusive) the candidates must lie in besides; the region then spans only
        that box grown by r (:func:`~entromap.explore.frontier.map_box`, a whole-map search's).
    body : RobotBody, optional
        The robot's body (the platform's description), for the straight path's sweep and where its
        base stands; the planner's by default, else a Scout's (:class:`RobotBody`'s defaults).
    planner : Planner, optional
        The robot's planner (:mod:`entromap.explore.planner`), built by the caller with the obstacles
        it knows of; by default :func:`~entromap.explore.planner.robot_planner`'s (round the
        teammates' bodies, no other obstacles). On an unbounded map it plans over this context's region.
    trace : SelectionTrace, optional
        Where strategies note their runner-up (:func:`~entromap.explore.selection.offer_runner_up`);
        None (the default) skips that bookkeeping.
    ignore : collection of int
        Packed keys of voxels the robot went to see and could not (:attr:`ignored`): strategies
        that aim at unobserved voxels leave them out.
    team_terms : collection of str
        Which of :data:`TEAM_TERMS` see the teammates (all by default); the others treat them as
        absent, to tell which term changed a choice (:mod:`entromap.explore.counterfactual`).
    """

    def __init__(self, m, pose: Pose, r: float, alpha: float, teammates=(), params: ExploreParams | None = None,
                 search_radius: float | None = None, body: RobotBody | None = None, planner: Planner | None = None,
                 trace: SelectionTrace | None = None, ignore=(), team_terms=TEAM_TERMS, search_box=None):
        check_instance("pose", pose, Pose)
        r, alpha = check_visibility(r, alpha)
        search_radius = r if search_radius is None else positive("search_radius", search_radius)
        params = ExploreParams() if params is None else params
        check_instance("params", params, ExploreParams)
        teammates, team_terms = check_team(teammates, team_terms)
        if not all(hasattr(m, a) for a in ("grid", "bins", "dense_entropy", "dense_expected_coverage")):
            raise TypeError(f"m must be a VoxelMap, got {type(m).__name__}")
        if trace is not None:
            check_instance("trace", trace, SelectionTrace)
        if planner is None:
            planner = robot_planner(m, pose, params, body, teammates, team_terms=team_terms)
        check_instance("planner", planner, Planner)
        body = planner.body if body is None else body
        check_instance("body", body, RobotBody)
        if body != planner.body:
            raise ValueError("planner must be built for this body, got one for another")
        if not planner.plans_with(params):
            raise ValueError("planner must be built with these params' navigation parameters "
                             f"({', '.join(NAVIGATION_PARAMS)}), got other ones")
        if search_box is not None:
            search_box = tuple(np.asarray(b, dtype=np.int64).reshape(3) for b in search_box)
        region = Region(m, pose.position, search_radius + r, params.occlusion_aware, params.occlusion_threshold,
                        planner.profiler, within=None if search_box is None else grown_box(search_box, r / m.voxel_size))
        p, q = plane_axes(pose, params.plane)
        planner = planner.over(region.planning_region)
        base = body.base_of(pose.position, pose.yaw)
        self._set(map=m, pose=pose, r=r, alpha=alpha, search_radius=search_radius, params=params, body=body,
                  trace=trace, ignore=np.fromiter(ignore, dtype=np.int64), region=region, planner=planner,
                  team=TeamRegion(region, teammates, team_terms, camera_fields(body, params)), p=p, q=q, base=base,
                  neighbourhood=Neighbourhood(region, pose, search_radius, p, q, search_box),
                  profiler=planner.profiler,
                  make=ViewpointFactory(pose, base, body, params.plane, params.path, planner, m.grid))

    # -- the parts' values, read through the context ------------------------------------
    grid, voxel_size, floor, empty, lo, hi, shape = (Part("region") for _ in range(7))
    entropy, expected_coverage, observed, covered, blocked = (Part("region") for _ in range(5))
    teammates, team_terms, team_visible, team_weights, team_drop_weights, team_bodies = \
        (Part("team") for _ in range(6))
    candidates, gradient, gaze = (Part("neighbourhood") for _ in range(3))
    path_field: PathField = Part("planner")

    @property
    def timings(self) -> dict[str, float]:
        """Seconds spent in each term so far (a copy), for the benchmark."""
        return dict(self.profiler.timings)

    @cached_property
    def ignored(self) -> np.ndarray:
        """Which voxels of the region are in :attr:`ignore`."""
        return self.region.mask(self.ignore)

    def widened(self, search_radius: float, params: ExploreParams | None = None, search_box=None
                ) -> "SelectionContext":
        """The same robot, map, team, planner and trace, with candidates within ``search_radius`` (and
        ``search_box``, if given), and other ``params``, if given: the planner's navigation fields must stay."""
        return SelectionContext(self.map, self.pose, self.r, self.alpha, self.teammates,
                                self.params if params is None else params, search_radius=search_radius,
                                body=self.body, planner=self.planner, trace=self.trace, ignore=self.ignore,
                                team_terms=self.team_terms, search_box=search_box)

    # -- the way to the candidates (eqs. 23, 32) ------------------------------------------
    @cached_property
    def cost(self) -> np.ndarray:
        """ϑ(x, l) of each candidate, eq. (32), with the length of the way there (:meth:`travel`)."""
        return cost_factor(self.travel(), self.r)

    def travel(self, which=None, gaze=None) -> np.ndarray:
        """Length of the way to candidates ``which``, m: ‖u(x, l)‖ (eq. 23) on the straight path,
        the planned path's length (inf where there is none) on ``"planned"``; ``gaze`` as in
        :meth:`cone_sums` (the platform stands behind its sensor, so the gaze moves the goal)."""
        which = self._which(which)
        if self.params.path == "straight":
            return self.candidates.distance[which]
        return self.path_field.distance_to(self.base_goals(which, gaze))

    @timed
    def planned_ways(self, which=None, gaze=None) -> tuple[np.ndarray, np.ndarray]:
        """ρ (eq. 30) along the planned paths to candidates ``which`` and the paths' lengths, m (inf
        where there is none): :meth:`reachability` and :meth:`travel` on ``"planned"``, each base goal
        found and looked up once; ``gaze`` as in :meth:`cone_sums`."""
        distance, swept = self.path_field.ways(self.base_goals(self._which(which), gaze))
        return reachability(swept, ~np.isfinite(distance)), distance

    def may_reach(self, which=None) -> np.ndarray:
        """Whether a view at candidates ``which`` may have a way there: on ``"planned"`` paths, only where
        the path field's component holds a cell within the sensor's offset from the base (any gaze's
        base goal lies that near its candidate); always on the straight path."""
        which = self._which(which)
        if self.params.path == "straight" or len(which) == 0:
            return np.ones(len(which), dtype=bool)
        return self.path_field.reachable_near(self.candidates.centres[which, :2], abs(self.body.sensor_forward_m))

    def base_goals(self, which, gaze=None) -> np.ndarray:
        """Base positions (n, 2) that put the sensor on candidates ``which`` gazing at their gaze."""
        return self.body.base_from_sensor(self.candidates.centres[which, :2], self._gazes(which, gaze)[:, :2])

    # -- visible regions (eqs. 12, 15) -------------------------------------------------
    @cached_property
    def views(self) -> Views:
        """The candidates' visible regions."""
        ring = gaze_ring(self.pose, self.params.plane, self.p, self.q, self.params.gaze_directions)
        return Views(self.region, ring, self.candidates.local, self.r, self.alpha, self.params.occlusion_aware,
                     self.fields)

    @property
    def fields(self) -> tuple[float, float] | None:
        """The camera's (horizontal, vertical) half fields, rad, when views are its frustum
        (``ExploreParams.visible_region``); None for eq. (12)'s cone."""
        return camera_fields(self.body, self.params)

    @property
    def ring(self):
        """The candidates' gaze axes: the sensor turned in Γ (``gaze_directions`` of them)."""
        return self.views.ring

    @cached_property
    def gaze_axis(self) -> np.ndarray:
        """The ring axis (an index into :attr:`ring`) each candidate's visible region is taken at."""
        return self.ring.nearest(self.gaze)

    def cone_table(self, which=None, gaze=None):
        """Visible-region offsets (eq. 12 in voxels) for at least the gaze axes of candidates ``which``
        (:meth:`Views.cone_table`); ``gaze`` as in :meth:`cone_sums`."""
        return self.views.cone_table(self._axes(self._which(which), gaze))

    def cone_sums(self, weights, which=None, gaze=None, blocked=None):
        """Sums of dense ``weights`` (K, *shape) over each candidate's visible voxels Z_i(Y_l).

        Returns ``(sums (n, K), flags (n,), counts (n,))`` where ``flags`` ORs
        :attr:`team_bodies` over the region: bit j when teammate j is in view.
        The views are taken at the candidates' :attr:`gaze`, or at ``gaze``
        (n, 3), directions in Γ, one per entry of ``which`` (which may repeat a
        candidate to try it with several gazes), for strategies that aim otherwise. ``blocked`` (dense
        bool) replaces :attr:`blocked` as what hides voxels (:attr:`occluded_by_team`).
        """
        which = self._which(which)
        return self.views.cone_sums(weights, which, self._axes(which, gaze), self.team_bodies, blocked)

    @cached_property
    def occluded_by_team(self) -> np.ndarray:
        """What hides voxels from a view when the teammates' bodies at their announced viewpoints do, as
        covered voxels do (:attr:`blocked`, or nothing, with them): the occlusion η (eq. 31) stands for.
        Without them when η is not a team term or is switched off (``params.non_interference``)."""
        own = np.zeros(self.shape, dtype=bool) if self.blocked is None else self.blocked
        if "eta" not in self.team_terms or not self.params.non_interference:
            return own
        return own | (self.team_bodies != 0)

    def view_keys(self, i: int, gaze, where: np.ndarray) -> np.ndarray:
        """Packed keys of the voxels of candidate ``i``'s visible region Z_i(Y_l), gazing along ``gaze``
        (3,), where the dense mask ``where`` (over the region) holds."""
        return self.views.keys(i, int(self._axes(np.array([i]), np.reshape(gaze, (1, 3)))[0]), where)

    # -- the team (eqs. 30, 31) ---------------------------------------------------------
    @property
    def clearance_radius(self) -> float:
        """Radius of the body the paths are checked with: the body's radius + ``standoff_m``, m."""
        return self.body.radius_m + self.params.standoff_m

    @timed
    def reachability(self, which=None, teammates: bool = True, coverage=None, bodies=None, gaze=None) -> np.ndarray:
        """ρ(x, l), eq. (30), over the voxels the body sweeps on its way to each candidate.

        On ``ExploreParams.path = "planned"`` the way is the planned path
        (:attr:`path_field`), which keeps out of covered voxels and teammates'
        bodies: ρ is 1 − the largest E[C] the body sweeps on it, 0 where there
        is no path. ``gaze`` as in :meth:`cone_sums`. The other arguments
        concern the straight path only.

        On ``"straight"`` (the paper's) the body sweeps the straight line. It is
        ``ExploreParams.standoff_m`` wider than the body's radius: the platform
        stops short of obstacles, and a target it cannot reach would be chosen again.
        ``teammates=False`` ignores the teammates' bodies (the uncoordinated method).
        ``coverage`` and ``bodies`` (arrays of the region's shape) replace
        :attr:`expected_coverage` and :attr:`team_bodies` for strategies that
        let some voxels pass.
        """
        which = self._which(which)
        if self.params.path == "planned":
            return self.planned_ways(which, gaze)[0]
        eps, lo = self.voxel_size, self.lo
        x = self.pose.position
        centres = self.candidates.centres[which]
        top = np.floor(np.maximum(centres[:, 2], x[2]) / eps + 1e-9).astype(np.int64) - lo[2]
        low = body_layers(self.grid, self.floor + self.params.ground_clearance, x[2])[0] - lo[2]
        bits = self.team_bodies if bodies is None else bodies
        if not (teammates and self.teammates and "rho" in self.team_terms):
            bits = np.zeros(self.shape, dtype=np.int64)
        coverage = self.expected_coverage if coverage is None else coverage
        for name, arr in (("coverage", coverage), ("bodies", bits)):
            if np.shape(arr) != self.shape:
                raise ValueError(f"{name} must have the region's shape {self.shape}, got {np.shape(arr)}")
        max_c, hit = swept_maxima(coverage, bits, x[:2] / eps - lo[:2], centres[:, :2] / eps - lo[:2],
                                  top, self.clearance_radius / eps, low)
        return reachability(max_c, hit != 0)

    @timed
    def interference(self, flags, which=None, gaze=None) -> np.ndarray:
        """η(l), eq. (31), from the flags of :meth:`cone_sums` (teammates in view); ``gaze`` as there. Ones
        when η is not a team term or is switched off (``params.non_interference``, the ablation)."""
        which = self._which(which)
        if "eta" not in self.team_terms or not self.params.non_interference:
            return np.ones(len(which))
        mates = np.array([t.centre_of_mass(self.floor) for t in self.teammates]).reshape(-1, 3)
        centres = body_centre(self.candidates.centres[which], self.floor)
        return non_interference(self._gazes(which, gaze), centres, mates, flags, self.r)

    # -- the result -----------------------------------------------------------------------
    def viewpoint(self, i: int, utility: float, terms: dict, gaze=None, targets=None) -> Viewpoint:
        """The Viewpoint of candidate ``i``: w(l), gaze p̂(l) (or ``gaze`` (3,), in Γ) and the sensor pose on
        arrival; ``targets`` as :attr:`Viewpoint.targets`."""
        gaze = self._gazes(np.array([i]), None if gaze is None else np.reshape(gaze, (1, 3)))[0].copy()
        return self.make.at(self.candidates.centres[i].copy(), gaze, utility, terms, self.candidates.index[i].copy(),
                            targets)

    def viewpoint_from(self, base, gaze, utility: float, terms: dict, targets=None) -> Viewpoint:
        """The Viewpoint of the robot's base standing at ``base`` (2,) with its sensor (at its current
        height) gazing along ``gaze`` (3,), in Γ; ``targets`` as :attr:`Viewpoint.targets`."""
        return self.make.from_base(base, gaze, utility, terms, targets)

    def _which(self, which):
        return np.arange(len(self.candidates.index)) if which is None else np.asarray(which, dtype=np.int64)

    def _gazes(self, which, gaze) -> np.ndarray:
        """Unit gazes of candidates ``which``: :attr:`gaze`, or the ``gaze`` (n, 3) a strategy gives."""
        return self.gaze[which] if gaze is None else unit_gazes(gaze, len(which))

    def gaze_axes(self, gaze) -> np.ndarray:
        """The ring axis nearest each of the directions ``gaze`` (n, 3) in Γ, whatever the candidate:
        a fan's few gazes found once for all its views."""
        return self.ring.nearest(unit_gazes(gaze, len(gaze)))

    def _axes(self, which, gaze) -> np.ndarray:
        """The ring axis of each candidate's view: :attr:`gaze_axis`, or the axes nearest ``gaze``."""
        return self.gaze_axis[which] if gaze is None else self.ring.nearest(self._gazes(which, gaze))
