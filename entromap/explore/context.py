"""What a selection strategy works from: one robot's map around it, its candidates and its team.

A :class:`SelectionContext` reads the map's dense arrays once, over the region
the selection can touch: the candidates lie within the search radius of the
robot (r, or more for strategies that search farther) and see within r of
themselves, so a box of half-size search radius + r. It computes each term of
eqs. (24)-(32) on demand and caches what the terms share. Strategies
(:mod:`entromap.explore.selection`) compose these terms.
"""
from __future__ import annotations

import time
from functools import cached_property, wraps
from typing import NamedTuple

import numpy as np

from entromap.body import RobotBody
from entromap.explore.cones import GazeRing, cone_mask, cone_sums, cone_table
from entromap.explore.cost import cost_factor
from entromap.explore.gradient import entropy_gradient, gaze_direction, normalised_magnitude, plane_gradient
from entromap.explore.interference import non_interference
from entromap.explore.mutual_information import team_visible_voxels
from entromap.explore.params import ExploreParams
from entromap.explore.plane import neighbourhood, plane_axes, project_on_plane
from entromap.explore.reachability import reachability, swept_maxima
from entromap.explore.team import Teammate, body_centre, body_layers
from entromap.explore.trace import SelectionTrace
from entromap.explore.viewpoint import Viewpoint
from entromap.explore.visibility import check_visibility, visible_voxels
from entromap.navigation import Obstacle, Path, PathField, Traversability
from entromap.geometry import pack_keys, unpack_keys
from entromap.pose import Pose
from entromap.validate import check_instance, positive

MAX_TEAMMATES = 62   # one bit each in an int64 flag word
TEAM_TERMS = ("lambda", "eta", "rho")
"""The terms of eq. (33) through which teammates reach a selection: λ (eq. 29, their views W_i), η (eq. 31,
their bodies in view) and ρ (eq. 30, their bodies in the way, and the planner's detours round them)."""


def _timed(fn):
    """Add the call's own wall time (less that of timed calls inside it) to ``self.timings``."""
    @wraps(fn)
    def wrapper(self, *args, **kwargs):
        self._nested.append(0.0)
        t0 = time.perf_counter()
        try:
            return fn(self, *args, **kwargs)
        finally:
            elapsed = time.perf_counter() - t0
            inner = self._nested.pop()
            self.timings[fn.__name__] = self.timings.get(fn.__name__, 0.0) + elapsed - inner
            if self._nested:
                self._nested[-1] += elapsed
    return wrapper


class Candidates(NamedTuple):
    """The voxels of N_Γ(x, r) (eq. 24)."""

    index: np.ndarray      # (N, 3) global voxel indices l
    local: np.ndarray      # (N, 3) indices into the context's dense arrays
    centres: np.ndarray    # (N, 3) w(l), m
    distance: np.ndarray   # (N,) ‖u(x, l)‖, m (eq. 23)


class Gradient(NamedTuple):
    """The entropy gradient at the candidates (eqs. 25-28)."""

    plane: np.ndarray      # (N, 3) ∇H_Γ(l), bits/m
    magnitude: np.ndarray  # (N,) ‖∇H_Γ(l)‖_N in [0, 1]
    gaze: np.ndarray       # (N, 3) p̂(l), zero rows where ∇H_Γ(l) = 0


class SelectionContext:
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
    body : RobotBody, optional
        The robot's body (the platform's description), for the planner and the
        straight path's sweep; by default a Scout's (:class:`RobotBody`'s defaults).
    obstacles : sequence of entromap.navigation.Obstacle
        Obstacles the planner avoids beyond the map and the teammates (those
        the platform's sonars stopped it at, say).
    avoid_teammates : bool
        Whether the planner keeps out of the teammates' bodies: where each
        stood as it announced, and where it said it was going.
    team_terms : collection of str
        Which of :data:`TEAM_TERMS` see the teammates (all by default); the others treat them as
        absent, to tell which term changed a choice (:mod:`entromap.explore.counterfactual`).
    trace : SelectionTrace, optional
        Where strategies note their runner-up (:func:`~entromap.explore.selection.offer_runner_up`);
        None (the default) skips that bookkeeping.
    ignore : collection of int
        Packed keys of voxels the robot went to see and could not (:attr:`ignored`): strategies
        that aim at unobserved voxels leave them out.
    """

    def __init__(self, m, pose: Pose, r: float, alpha: float, teammates=(), params: ExploreParams | None = None,
                 search_radius: float | None = None, body: RobotBody | None = None, obstacles=(),
                 avoid_teammates: bool = True, trace: SelectionTrace | None = None, ignore=(),
                 team_terms=TEAM_TERMS):
        check_instance("pose", pose, Pose)
        self.r, self.alpha = check_visibility(r, alpha)
        self.search_radius = self.r if search_radius is None else positive("search_radius", search_radius)
        params = ExploreParams() if params is None else params
        check_instance("params", params, ExploreParams)
        if isinstance(teammates, Teammate):
            raise TypeError("teammates must be a sequence of Teammate, got a single Teammate")
        teammates = [] if teammates is None else list(teammates)
        for j, t in enumerate(teammates):
            check_instance(f"teammates[{j}]", t, Teammate)
        if len(teammates) > MAX_TEAMMATES:
            raise ValueError(f"at most {MAX_TEAMMATES} teammates are supported, got {len(teammates)}")
        if not all(hasattr(m, a) for a in ("grid", "bins", "dense_entropy", "dense_expected_coverage")):
            raise TypeError(f"m must be a VoxelMap, got {type(m).__name__}")
        self.map, self.pose, self.teammates, self.params = m, pose, teammates, params
        if body is not None:
            check_instance("body", body, RobotBody)
        self.body = RobotBody() if body is None else body
        self.obstacles = list(obstacles)
        self.avoid_teammates = bool(avoid_teammates)
        self.team_terms = frozenset(team_terms)
        if not self.team_terms <= set(TEAM_TERMS):
            raise ValueError(f"team_terms must be among {TEAM_TERMS}, got {sorted(self.team_terms)}")
        if trace is not None:
            check_instance("trace", trace, SelectionTrace)
        self.trace = trace
        self.ignore = np.fromiter(ignore, dtype=np.int64)
        for j, o in enumerate(self.obstacles):
            check_instance(f"obstacles[{j}]", o, Obstacle)
        self.grid = m.grid
        self.voxel_size = m.voxel_size
        bounded = self.grid.bounds is not None
        self.floor = float(self.grid.bounds[0, 2]) if bounded else 0.0
        x = pose.position
        half = self.search_radius + self.r
        lo = self.grid.index(x[None] - half)[0] - 1
        hi = self.grid.index(x[None] + half)[0] + 2
        if bounded:
            lo, hi = np.maximum(lo, self.grid.lo_index), np.minimum(hi, self.grid.hi_index)
        self.empty = bool(np.any(hi <= lo))          # the robot is far outside the bounds
        self.lo, self.hi = lo, np.maximum(hi, lo + 1)
        self.shape = tuple(int(n) for n in self.hi - self.lo)
        self.p, self.q = plane_axes(pose, params.plane)
        self.timings: dict[str, float] = {}     # seconds spent in each term, for the benchmark
        self._nested: list[float] = []
        self._table, self._table_axes = None, np.zeros(params.gaze_directions, dtype=bool)

    # -- the map over the region --------------------------------------------------------
    @cached_property
    @_timed
    def entropy(self) -> np.ndarray:
        """H(C_l), bits, over the region (dense; unobserved voxels at log2 b)."""
        return self.map.dense_entropy(self.lo, self.hi)

    @cached_property
    @_timed
    def expected_coverage(self) -> np.ndarray:
        """E[C_l] over the region (dense; unobserved voxels at 0.5)."""
        return self.map.dense_expected_coverage(self.lo, self.hi)

    @cached_property
    @_timed
    def observed(self) -> np.ndarray:
        """Which voxels of the region have been observed."""
        return self.map.dense_observed(self.lo, self.hi)

    @cached_property
    @_timed
    def covered(self) -> np.ndarray:
        """Which voxels of the region are believed covered (:meth:`VoxelMap.observed_covered`)."""
        return self.map.dense_covered(self.lo, self.hi)

    @cached_property
    def ignored(self) -> np.ndarray:
        """Which voxels of the region are in :attr:`ignore`."""
        out = np.zeros(self.shape, dtype=bool)
        local = unpack_keys(self.ignore) - self.lo
        inside = np.all((local >= 0) & (local < self.shape), axis=1)
        out[tuple(local[inside].T)] = True
        return out

    @cached_property
    def blocked(self) -> np.ndarray | None:
        """Voxels that hide what lies behind them (occlusion-aware mode), else None."""
        if not self.params.occlusion_aware:
            return None
        if self.params.occlusion_threshold is None:
            return self.covered
        return self.expected_coverage > self.params.occlusion_threshold

    # -- candidates and the gradient (eqs. 23-28) --------------------------------------
    @cached_property
    @_timed
    def candidates(self) -> Candidates:
        """N_Γ(x, r), eq. (24) (within :attr:`search_radius` instead of r when that is given)."""
        if self.empty:
            idx = np.empty((0, 3), dtype=np.int64)
        else:
            idx = neighbourhood(self.grid, self.pose.position, self.search_radius, self.p, self.q, self.lo, self.hi)
        centres = self.grid.centre(idx)
        return Candidates(idx, idx - self.lo, centres, np.linalg.norm(centres - self.pose.position, axis=1))

    @cached_property
    @_timed
    def gradient(self) -> Gradient:
        """∇H_Γ(l), ‖∇H_Γ(l)‖_N and p̂(l) at the candidates, eqs. (25)-(28)."""
        g = plane_gradient(entropy_gradient(self.entropy, self.candidates.local, self.voxel_size), self.p, self.q)
        return Gradient(g, normalised_magnitude(g, self.voxel_size, self.map.bins), gaze_direction(g))

    @cached_property
    def gaze(self) -> np.ndarray:
        """Gaze of each candidate: p̂(l) (eq. 28) where ∇H_Γ(l) ≠ 0.

        Elsewhere (for strategies other than the paper's, which never pick such
        a voxel) the direction in Γ from the robot to the candidate, or the
        current heading in Γ for the robot's own voxel.
        """
        gaze = self.gradient.gaze.copy()
        undefined = ~gaze.any(axis=1)
        if undefined.any():
            away = project_on_plane(self.candidates.centres[undefined] - self.pose.position, self.p, self.q)
            away[~away.any(axis=1)] = self.p
            gaze[undefined] = gaze_direction(away)
        return gaze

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

    def widened(self, search_radius: float, params: ExploreParams | None = None) -> "SelectionContext":
        """The same robot, map, team, body, obstacles and trace, with candidates within ``search_radius``
        (and other ``params``, if given)."""
        return SelectionContext(self.map, self.pose, self.r, self.alpha, self.teammates,
                                self.params if params is None else params, search_radius=search_radius,
                                body=self.body, obstacles=self.obstacles, avoid_teammates=self.avoid_teammates,
                                trace=self.trace, ignore=self.ignore, team_terms=self.team_terms)

    # -- navigation over the robot's own map -------------------------------------------
    @property
    def base(self) -> np.ndarray:
        """Where the robot's base stands, (x, y) m: behind its sensor."""
        return self.body.base_of(self.pose.position, self.pose.yaw)

    def _teammate_discs(self) -> list[Obstacle]:
        if not self.avoid_teammates or "rho" not in self.team_terms:
            return []
        discs = []
        for t in self.teammates:
            target = self.body.base_of(t.pose.position, t.pose.yaw)
            discs += [Obstacle(tuple(t.position), t.body_radius), Obstacle(tuple(target), t.body_radius)]
        return discs

    def base_goals(self, which, gaze=None) -> np.ndarray:
        """Base positions (n, 2) that put the sensor on candidates ``which`` gazing at their gaze."""
        return self.body.base_from_sensor(self.candidates.centres[which, :2], self._gazes(which, gaze)[:, :2])

    @cached_property
    @_timed
    def path_field(self) -> PathField:
        """Geodesic distances from the robot's base over its traversability grid
        (:mod:`entromap.navigation`): the whole bounds, or the region when unbounded.
        Teammates' bodies stand where they reported being and where they said they were going
        (unless not :attr:`avoid_teammates`), beside :attr:`obstacles`."""
        return self.field_from(self.base, self.traversability(self._teammate_discs() + self.obstacles))

    def traversability(self, obstacles) -> Traversability:
        """The robot's traversability grid over its own map with ``obstacles``: the whole bounds, or
        the region when unbounded."""
        region = None if self.grid.bounds is not None else (self.lo[:2], self.hi[:2])
        return Traversability(self.map, self.body, self.params.standoff_m, self.params.ground_clearance,
                              position=self.base, region=region, unknown=self.params.unknown_cells,
                              obstacles=obstacles, min_returns=self.params.obstacle_returns)

    @staticmethod
    def field_from(start, grid: Traversability) -> PathField:
        """Geodesic distances over ``grid`` from a base at ``start``; a base beyond the grid plans from
        the nearest cell."""
        if not grid.cells(start)[1][0]:
            start = np.clip(start, (grid.lo + 0.5) * grid.cell_m, (grid.lo + np.array(grid.shape) - 0.5) * grid.cell_m)
        return PathField(grid, start)

    # -- visible regions (eqs. 12, 15) -------------------------------------------------
    @cached_property
    def ring(self) -> GazeRing:
        """The candidates' gaze axes: the sensor turned in Γ (``gaze_directions`` of them)."""
        n = self.params.gaze_directions
        if self.params.plane == "level":
            phi = self.pose.pitch
            return GazeRing(np.array([0.0, 0.0, -np.sin(phi)]), np.array([np.cos(phi), 0.0, 0.0]),
                            np.array([0.0, np.cos(phi), 0.0]), n)
        return GazeRing(np.zeros(3), self.p, self.q, n)

    @cached_property
    def gaze_axis(self) -> np.ndarray:
        """The ring axis (an index into :attr:`ring`) each candidate's visible region is taken at."""
        return self.ring.nearest(self.gaze)

    @_timed
    def cone_table(self, which=None, gaze=None):
        """Visible-region offsets (eq. 12 in voxels) for at least the gaze axes of candidates ``which``.

        Built once for the axes asked for and rebuilt (for the union) only when
        a later call needs more. ``gaze`` as in :meth:`cone_sums`.
        """
        axes = np.unique(self._axes(self._which(which), gaze))
        if self._table is None or not self._table_axes[axes].all():
            self._table_axes[axes] = True
            lz = self.candidates.local[:, 2]
            dz = (-int(lz.max()), self.shape[2] - 1 - int(lz.min())) if len(lz) else None
            self._table = cone_table(self.ring, self.r / self.voxel_size, self.alpha,
                                     with_ancestors=self.params.occlusion_aware, dz_range=dz,
                                     axes=np.flatnonzero(self._table_axes))
        return self._table

    @_timed
    def cone_sums(self, weights, which=None, gaze=None):
        """Sums of dense ``weights`` (K, *shape) over each candidate's visible voxels Z_i(Y_l).

        Returns ``(sums (n, K), flags (n,), counts (n,))`` where ``flags`` ORs
        :attr:`team_bodies` over the region: bit j when teammate j is in view.
        The views are taken at the candidates' :attr:`gaze`, or at ``gaze``
        (n, 3), directions in Γ, one per entry of ``which`` (which may repeat a
        candidate to try it with several gazes), for strategies that aim otherwise.
        """
        which = self._which(which)
        return cone_sums(self.cone_table(which, gaze), self.candidates.local[which], self._axes(which, gaze),
                         weights, self.team_bodies, self.blocked)

    # -- the team (eqs. 18, 19, 30, 31) -------------------------------------------------
    @cached_property
    @_timed
    def team_visible(self) -> np.ndarray:
        """W_i, eq. (18): voxels of the region the teammates see from their selected poses."""
        masks = [self._teammate_view(t) for t in self.teammates] if "lambda" in self.team_terms else []
        return team_visible_voxels(masks, self.shape)

    @cached_property
    def team_weights(self) -> np.ndarray:
        """H(C_l)·[l ∈ W_i]: summed over Z_i(Y_l) it is I(C_i(Y_l); T_i), eq. (9)."""
        return np.where(self.team_visible, self.entropy, 0.0)[None]

    @cached_property
    def team_drop_weights(self) -> np.ndarray:
        """ΔH(C_l)·[l ∈ W_i], with ΔH the entropy one more scan is expected to remove from voxel l
        (:meth:`entromap.VoxelMap.dense_scan_information`): summed over Z_i(Y_l), what the
        teammates' scans take from this view's information (for the ``coordinated-drop`` strategy)."""
        return np.where(self.team_visible, self.map.dense_scan_information(self.lo, self.hi), 0.0)[None]

    @cached_property
    @_timed
    def team_bodies(self) -> np.ndarray:
        """O_F\\i: int64 flags over the region, bit j where teammate j's body is."""
        bits = np.zeros(self.shape, dtype=np.int64)
        for j, t in enumerate(self.teammates):
            bits |= t.body_voxels(self.grid, self.lo, self.hi, self.floor).astype(np.int64) << j
        return bits

    def _teammate_view(self, mate: Teammate) -> np.ndarray:
        heading = mate.pose.heading()
        if self.blocked is None:
            return visible_voxels(self.grid, self.lo, self.hi, mate.pose.position, heading, mate.r, mate.alpha)
        table = cone_table(GazeRing(heading, np.zeros(3), np.zeros(3), 1), mate.r / self.voxel_size,
                           mate.alpha, with_ancestors=True)
        origin = self.grid.index(mate.pose.position[None])[0] - self.lo
        return cone_mask(table, origin, 0, self.shape, self.blocked)

    @property
    def clearance_radius(self) -> float:
        """Radius of the body the paths are checked with: the body's radius + ``standoff_m``, m."""
        return self.body.radius_m + self.params.standoff_m

    @_timed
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
            goals = self.base_goals(which, gaze)
            swept = self.path_field.swept_coverage(goals)
            return reachability(swept, ~np.isfinite(self.path_field.distance_to(goals)))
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

    @_timed
    def interference(self, flags, which=None, gaze=None) -> np.ndarray:
        """η(l), eq. (31), from the flags of :meth:`cone_sums` (teammates in view); ``gaze`` as there."""
        which = self._which(which)
        if "eta" not in self.team_terms:
            return np.ones(len(which))
        mates = np.array([t.centre_of_mass(self.floor) for t in self.teammates]).reshape(-1, 3)
        centres = body_centre(self.candidates.centres[which], self.floor)
        return non_interference(self._gazes(which, gaze), centres, mates, flags, self.r)

    def view_keys(self, i: int, gaze, where: np.ndarray) -> np.ndarray:
        """Packed keys of the voxels of candidate ``i``'s visible region Z_i(Y_l), gazing along ``gaze``
        (3,), where the dense mask ``where`` (over the region) holds."""
        which, gaze = np.array([i]), np.reshape(gaze, (1, 3))
        view = cone_mask(self.cone_table(which, gaze), self.candidates.local[i], int(self._axes(which, gaze)[0]),
                         self.shape, self.blocked)
        return pack_keys(np.argwhere(view & where) + self.lo)

    # -- the result -----------------------------------------------------------------------
    def viewpoint(self, i: int, utility: float, terms: dict, gaze=None, targets=None) -> Viewpoint:
        """The Viewpoint of candidate ``i``: w(l), gaze p̂(l) (or ``gaze`` (3,), in Γ) and the sensor pose on
        arrival; ``targets`` as :attr:`Viewpoint.targets`."""
        position = self.candidates.centres[i].copy()
        gaze = self._gazes(np.array([i]), None if gaze is None else np.reshape(gaze, (1, 3)))[0].copy()
        return self._viewpoint(position, gaze, utility, terms, self.candidates.index[i].copy(),
                               self.body.base_of(position, float(np.arctan2(gaze[1], gaze[0]))), targets)

    def viewpoint_from(self, base, gaze, utility: float, terms: dict, targets=None) -> Viewpoint:
        """The Viewpoint of the robot's base standing at ``base`` (2,) with its sensor (at its current
        height) gazing along ``gaze`` (3,), in Γ; ``targets`` as :attr:`Viewpoint.targets`."""
        gaze = np.asarray(gaze, dtype=np.float64) / np.linalg.norm(gaze)
        position = np.append(np.asarray(base, dtype=np.float64) + self.body.sensor_forward_m * gaze[:2],
                             self.pose.position[2])
        index = self.grid.index(position[None])[0]
        return self._viewpoint(position, gaze, utility, terms, index, np.asarray(base, dtype=np.float64), targets)

    def _viewpoint(self, position, gaze, utility, terms, index, base, targets=None) -> Viewpoint:
        yaw = float(np.arctan2(gaze[1], gaze[0]))
        if self.params.plane == "level":
            pose = Pose(position, yaw, self.pose.pitch, self.pose.roll)
        else:
            pose = Pose(position, yaw, float(-np.arcsin(np.clip(gaze[2], -1, 1))), self.pose.roll)
        t0 = time.perf_counter()
        path = self.path_to(base)
        terms = dict(terms)
        if self.params.path == "planned":      # the grid, the costs and this path, for the mission summary
            terms["planning_ms"] = 1000 * (self.timings.get("path_field", 0.0) + time.perf_counter() - t0)
        return Viewpoint(position, gaze, yaw, pose, float(utility), terms, index, path, targets)

    def path_to(self, goal) -> Path | None:
        """The base's way from where it stands to ``goal`` (2,): planned, or straight on ``"straight"``."""
        if self.params.path == "planned":
            return self.path_field.path_to(goal)
        start = self.base
        return Path(np.stack([start, goal]), float(np.linalg.norm(goal - start)))

    def _which(self, which):
        return np.arange(len(self.candidates.index)) if which is None else np.asarray(which, dtype=np.int64)

    def _gazes(self, which, gaze) -> np.ndarray:
        """Unit gazes of candidates ``which``: :attr:`gaze`, or the ``gaze`` (n, 3) a strategy gives."""
        if gaze is None:
            return self.gaze[which]
        gaze = np.asarray(gaze, dtype=np.float64)
        if gaze.shape != (len(which), 3) or not np.all(np.isfinite(gaze)):
            raise ValueError(f"gaze must be a finite ({len(which)}, 3) array, one per candidate, got shape {gaze.shape}")
        norm = np.linalg.norm(gaze, axis=1, keepdims=True)
        if np.any(norm == 0):
            raise ValueError("gaze directions must be non-zero")
        return gaze / norm

    def view_axes(self, which=None, gaze=None) -> np.ndarray:
        """The ring axis (an index into :attr:`ring`) of the views of candidates ``which``; ``gaze`` as in
        :meth:`cone_sums`."""
        return self._axes(self._which(which), gaze)

    def _axes(self, which, gaze) -> np.ndarray:
        """The ring axis of each candidate's view: :attr:`gaze_axis`, or the axes nearest ``gaze``."""
        return self.gaze_axis[which] if gaze is None else self.ring.nearest(self._gazes(which, gaze))
