"""Selection of the next viewpoint (paper §V-C.7, eq. 33).

A strategy is a function ``fn(context) -> Viewpoint | None`` under a name in
:data:`~entromap.explore.registry.STRATEGIES`; :func:`select_viewpoint` builds
the :class:`SelectionContext` and calls it. The paper's two methods live here:
``"coordinated"`` (eq. 33 with every term) and ``"uncoordinated"`` (its earlier
method: no λ, no η, teammates ignored). Other strategies plug in with
:func:`~entromap.explore.registry.register_strategy`.

Beyond the paper, the robot may also go to the nearest view of the 3-D
frontier anywhere in its map (:func:`~entromap.explore.frontier.view_frontier`):
for every strategy when it finds nothing to do (eq. 33: no candidate of positive
utility in N_Γ(x, r)), and for the paper's two, by default, whenever that view's
utility (the frontier's gradient · ρ − κϑ along the path) beats the best of
N_Γ(x, r) (``ExploreParams.frontier_views``). Only a robot that can reach no
view of the frontier selects nothing.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Collection, Sequence

import numpy as np
from numpy.typing import ArrayLike

from entromap.body import RobotBody
from entromap.explore.context import TEAM_TERMS, SelectionContext
from entromap.explore.frontier import view_frontier
from entromap.explore.nonredundancy import non_redundancy
from entromap.explore.params import ExploreParams
from entromap.explore.planner import Planner, robot_planner
from entromap.explore.registry import DEFAULT_STRATEGY, EQ33_STRATEGIES, STRATEGIES, TEAM_AWARE
from entromap.explore.team import Teammate
from entromap.explore.trace import BASELINE, EQ33, FRONTIER, SelectionTrace
from entromap.explore.viewpoint import Viewpoint
from entromap.map import VoxelMap
from entromap.navigation import Obstacle
from entromap.pose import Pose

_CHUNK = 128   # candidates evaluated per step of the coordinated search


def select_viewpoint(m: VoxelMap, pose: Pose, r: float, alpha: float, teammates: Sequence[Teammate] = (),
                     params: ExploreParams | None = None, strategy: str = DEFAULT_STRATEGY,
                     body: RobotBody | None = None, obstacles: Sequence[Obstacle] = (),
                     ignore: Collection[int] = (), avoid_teammates: bool = True, sensor_range: float | None = None,
                     trace: SelectionTrace | None = None, team_terms: Collection[str] = TEAM_TERMS,
                     planner: Planner | None = None) -> Viewpoint | None:
    """The robot's next viewpoint (with the path there), or None when the strategy finds nothing to do.

    Parameters
    ----------
    m : entromap.VoxelMap
        The robot's map.
    pose : Pose
        Current sensor pose Y = (x, a).
    r, alpha : float
        Current visibility parameters (m, rad), e.g. from eq. (14).
    teammates : sequence of Teammate
        The other robots' last announced (Y_s_j, r_j, α_j) and bodies.
    params : ExploreParams, optional
    strategy : str
        A name in :data:`STRATEGIES`.
    body : RobotBody, optional
        The robot's body (see :class:`SelectionContext`).
    obstacles : sequence of entromap.navigation.Obstacle
        Obstacles the planner avoids beyond the map and the teammates (what the sonars stopped it at).
    ignore : collection of int
        Packed keys of voxels the robot went to see twice and did not: the views of the frontier
        and the coverage baseline no longer aim at them.
    avoid_teammates : bool
        Whether the planner keeps out of the teammates' bodies (:func:`~entromap.explore.planner.robot_planner`).
    sensor_range : float, optional
        How far the sensor sees at most, m, for views of the frontier (r by default).
    trace : SelectionTrace, optional
        Filled with this selection's outcome: the choice, where it came from, its runner-up
        (the best option it beat) and, when nothing is chosen, why.
    team_terms : collection of str
        Which of λ, η, ρ see the teammates (:data:`~entromap.explore.context.TEAM_TERMS`; all by default).
    planner : Planner, optional
        The robot's planner, built by the caller; by default ``robot_planner`` of ``body``,
        ``obstacles``, ``avoid_teammates`` and ``team_terms`` (which it then replaces).
    """
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; known: {sorted(STRATEGIES)}")
    if planner is None:
        planner = robot_planner(m, pose, ExploreParams() if params is None else params, body, teammates, obstacles,
                                avoid_teammates, team_terms)
    ctx = SelectionContext(m, pose, r, alpha, teammates, params, body=body, planner=planner, trace=trace,
                           ignore=ignore, team_terms=team_terms)
    own = EQ33 if strategy in EQ33_STRATEGIES else BASELINE
    if trace is not None:
        trace.reset(strategy, own)
    vp, far = STRATEGIES[strategy](ctx), None
    if vp is None or (strategy in EQ33_STRATEGIES and ctx.params.frontier_views == "compete"):
        far = view_frontier(ctx, strategy in TEAM_AWARE and bool(ctx.teammates), sensor_range)
    chosen = far if vp is None or (far is not None and far.utility > vp.utility) else vp
    if trace is not None:
        trace.settle(chosen, FRONTIER if chosen is far else own,
                     [(source, v) for source, v in ((own, vp), (FRONTIER, far)) if v is not chosen])
    return chosen


def offer_runner_up(ctx: SelectionContext, values, k: int, which, gaze=None) -> None:
    """When tracing, note the runner-up of a choice: the best of ``values`` but entry ``k`` (the
    chosen), candidate ``which[j]`` gazing at its :attr:`~SelectionContext.gaze` (or ``gaze[j]``)."""
    if ctx.trace is None:
        return
    rest = np.array(values, dtype=np.float64)
    rest[k] = -np.inf
    j = int(np.argmax(rest))
    if np.isfinite(rest[j]):
        i = int(which[j])
        ctx.trace.offer(ctx.candidates.centres[i], ctx.gaze[i] if gaze is None else gaze[j], rest[j])


def utility(gradient: ArrayLike, lam: ArrayLike, rho: ArrayLike, eta: ArrayLike, cost: ArrayLike,
            kappa: float) -> np.ndarray:
    """‖∇H_Γ(l)‖_N · λ(l) · ρ(x, l) · η(l) − κ · ϑ(x, l), the argument maximised in eq. (33)."""
    return np.asarray(gradient) * lam * rho * eta - kappa * np.asarray(cost)


def coordinated(ctx: SelectionContext) -> Viewpoint | None:
    """Eq. (33) with non-redundancy, reachability through the team, and non-interference."""
    return eq33_choice(ctx, coordinate=True)


def coordinated_drop(ctx: SelectionContext) -> Viewpoint | None:
    """Beyond the paper: ``coordinated`` with λ (eq. 29) charging each voxel of the view that a
    teammate's view W_i shares the entropy one more scan is expected to remove from it
    (:attr:`SelectionContext.team_drop_weights`) rather than its whole entropy. A teammate's scan
    takes only that much of what this robot's view would learn there: under the default evidence
    1.1 bits of an unexplored voxel's 7, less once it is observed, so overlap costs what it wastes."""
    return eq33_choice(ctx, coordinate=True, weights=ctx.team_drop_weights)


def coordinated_occlusion_aware(ctx: SelectionContext) -> Viewpoint | None:
    """Beyond the paper: ``coordinated`` with every visible region occlusion-aware
    (``ExploreParams.occlusion_aware``): the robot's views Z_i (eq. 15), the teammates' W_i (eq. 18,
    for λ) and the views η looks for teammates in (eq. 31) end at the first voxel believed covered, so
    λ and η count only space a camera can see, not the inside of a shelf or the room behind a wall."""
    seen = ctx.widened(ctx.search_radius, replace(ctx.params, occlusion_aware=True))   # the same planner
    return eq33_choice(seen, coordinate=True)


def uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """The paper's earlier single-robot method: eq. (33) without λ and η, teammates ignored."""
    return eq33_choice(ctx, coordinate=False)


def coordinated_drop_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``coordinated-drop``'s twin: its λ is all that differs from ``coordinated``, so without the
    teammates' views it is ``uncoordinated``."""
    return eq33_choice(ctx, coordinate=False)


def coordinated_occlusion_aware_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``coordinated-occlusion-aware``'s twin: the occlusion-aware views Z_i without λ and η."""
    seen = ctx.widened(ctx.search_radius, replace(ctx.params, occlusion_aware=True))   # the same planner
    return eq33_choice(seen, coordinate=False)


def eq33_choice(ctx: SelectionContext, coordinate: bool, weights: np.ndarray | None = None,
                within: np.ndarray | None = None) -> Viewpoint | None:
    """Eq. (33) over N_Γ(x, r), or over the candidates ``within`` (bool) of it, or None when no candidate
    has positive utility; λ's mutual information is the cone sum of ``weights``
    (:attr:`SelectionContext.team_weights`, eq. 9, by default)."""
    kappa = ctx.params.kappa
    grad, cost = ctx.gradient.magnitude, ctx.cost
    # λ, ρ, η <= 1, so gradient − κϑ bounds the utility: the rest can never win.
    # (Candidates with no path there have an infinite cost.)
    reachable = np.isfinite(cost) if within is None else np.isfinite(cost) & within
    cand = np.flatnonzero(reachable & (grad - kappa * np.where(reachable, cost, 0.0) > 0))
    if len(cand) == 0:
        return None
    coordinate = coordinate and bool(ctx.teammates)
    rho = ctx.reachability(cand, teammates=coordinate)
    bound = grad[cand] * rho - kappa * cost[cand]
    keep = bound > 0
    cand, rho, bound = cand[keep], rho[keep], bound[keep]
    if len(cand) == 0:
        return None
    if not coordinate:
        best = int(np.argmax(bound))
        offer_runner_up(ctx, bound, best, cand)
        return _result(ctx, cand[best], bound[best], 1.0, rho[best], 1.0, None)
    # Exact branch and bound: visit candidates by decreasing bound g·ρ − κϑ and stop
    # once no remaining bound can beat the best utility found (λ·η <= 1), or, when
    # tracing, the runner-up.
    order = np.argsort(-bound, kind="stable")
    weights = ctx.team_weights if weights is None else weights
    ctx.cone_table(cand)           # one table for every candidate the search may visit
    places = 1 if ctx.trace is None else 2
    best = []                      # the best `places` (u, candidate, λ, η), best first; the first found wins ties
    for start in range(0, len(order), _CHUNK):
        chunk = order[start:start + _CHUNK]
        if len(best) == places and bound[chunk[0]] <= best[-1][0]:
            break
        sums, flags, _ = ctx.cone_sums(weights, cand[chunk])
        lam = non_redundancy(sums[:, 0], ctx.params.xi_bits)
        eta = ctx.interference(flags, cand[chunk])
        u = utility(grad[cand[chunk]], lam, rho[chunk], eta, cost[cand[chunk]], kappa)
        top = np.argsort(-u, kind="stable")[:places]
        best = sorted(best + [(u[j], chunk[j], lam[j], eta[j]) for j in top], key=lambda b: -b[0])[:places]
    if not best or best[0][0] <= 0:
        return None
    offer_runner_up(ctx, [b[0] for b in best], 0, cand[[b[1] for b in best]])
    best_u, k, lam, eta = best[0]
    return _result(ctx, cand[k], best_u, lam, rho[k], eta, weights[0])


def _result(ctx: SelectionContext, i: int, value: float, lam: float, rho: float, eta: float,
            team: np.ndarray | None) -> Viewpoint:
    team = np.zeros(ctx.shape) if team is None else team       # T_i is empty when ignored
    sums, _, _ = ctx.cone_sums(np.stack([ctx.entropy, team]), [i])
    terms = {"gradient": float(ctx.gradient.magnitude[i]), "lambda": float(lam), "rho": float(rho),
             "eta": float(eta), "cost": float(ctx.cost[i]),
             "visible_entropy": float(sums[0, 0]), "mutual_information": float(sums[0, 1])}
    return ctx.viewpoint(i, value, terms)
