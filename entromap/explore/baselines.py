"""Baseline strategies from the field, on the same interface as the paper's.

Seven strategies, declared in :mod:`entromap.explore.registry`, to compare the
paper's method against:

``"nearest-frontier"``
    Frontier-based exploration (Yamauchi 1998): go to the nearest reachable
    frontier; no coordination.
``"utility-reduction"``
    Coordinated frontier exploration (Burgard et al. 2000): frontier targets
    trade their expected information against travel cost, and a teammate's
    target lowers the utility of the targets its sensor will cover.
``"coverage"``
    Next-best-view by coverage: the number of still-unobserved voxels in the
    view, under the paper's coordination (λ, ρ, η and the cost of eq. 33).
``"coverage-uncoordinated"``
    The same views without the coordination (λ = η = 1).
``"information-gain"``
    Next-best-view by expected information gain: ``coverage`` with each voxel of
    the view weighted by the entropy one more scan is expected to remove from it.
``"information-rate"``
    ``information-gain`` per second of the cycle (acquisition and drive), then the
    paper's eq. (33) once no view is worth it; ``"information-rate-uncoordinated"``
    the same without coordination.

Each works on the robot's :class:`~entromap.explore.context.SelectionContext`
and picks a voxel of the sensor's motion plane Γ (eq. 24) and a gaze in it;
the frontier methods search all of Γ, coverage its neighbourhood N_Γ(x, r)
first. Each returns None when nothing positive remains. All of them see the
problem through :func:`rebuilt`: views are occlusion-aware (a count of
unobserved voxels must not include the inside of a box), and targets must be
:func:`reachable` along the straight path of eq. (30) with room to spare, for
a strategy without memory would send the robot back, again and again, to a
target the platform cannot reach or a view the camera cannot take.

References
----------
.. [1] B. Yamauchi, "Frontier-based exploration using multiple robots", Proc.
   2nd Int. Conf. on Autonomous Agents, 1998, pp. 47-53.
.. [2] W. Burgard, M. Moors, D. Fox, R. Simmons and S. Thrun, "Collaborative
   multi-robot exploration", Proc. IEEE ICRA, 2000, pp. 476-481.
.. [3] C. Connolly, "The determination of next best views", Proc. IEEE ICRA,
   1985, pp. 432-435 (views scored by the unseen volume they cover).
.. [4] S. Isler, R. Sabzevari, J. Delmerico and D. Scaramuzza, "An information gain formulation
   for active volumetric 3D reconstruction", Proc. IEEE ICRA, 2016, pp. 3477-3484 (views scored
   by the expected information of the voxels they see).
.. [5] H. H. González-Baños and J.-C. Latombe, "Navigation strategies for exploring indoor
   environments", Int. J. Robotics Research 21(10-11), 2002, pp. 829-848 (a view's gain
   discounted by the length of the way there).
"""
from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from entromap.explore.bound import COARSE_BLOCK, best_first, cone_bounds, summed_volume
from entromap.explore.context import SelectionContext
from entromap.explore.cost import cost_factor
from entromap.explore.frontier import (cone_voxels, frontier_targets, frontiers, map_box, map_radius,  # noqa: F401
                                       reachable, reachable_ways)
from entromap.explore.gradient import gaze_direction
from entromap.explore.nonredundancy import non_redundancy
from entromap.explore.selection import eq33_choice, offer_runner_up, utility
from entromap.explore.viewpoint import Viewpoint
from entromap.geometry import pack_keys

def rebuilt(ctx: SelectionContext, whole_map: bool = False) -> SelectionContext:
    """The same selection problem as the baselines see it.

    - Views are occlusion-aware (``ExploreParams.occlusion_aware``) and the
      camera's frustum (``ExploreParams.visible_region``): the baselines count
      the unobserved voxels a view will see, so a voxel hidden behind a probably
      covered one (the inside of a box, which no view ever observes) or outside
      the camera's fields must not count, whatever the paper's method is
      configured with.
    - With ``whole_map``, candidates are sought in all of Γ (:func:`map_radius`) within r of what is
      observed (:func:`map_box`), as the frontier methods [1]_, [2]_ take frontiers anywhere in the map.
    """
    params = replace(ctx.params, occlusion_aware=True, visible_region="frustum")
    if not whole_map:
        return ctx.widened(ctx.search_radius, params)
    return ctx.widened(max(ctx.r, map_radius(ctx.map, ctx.pose.position)), params, map_box(ctx.map, ctx.r))


def nearest_frontier(ctx: SelectionContext) -> Viewpoint | None:
    """Yamauchi's frontier-based exploration [1]_: go to the nearest reachable frontier.

    l_s = argmin_{l ∈ T} ‖u(x, l)‖, with T the viewpoints of the frontier
    voxels (:func:`frontier_targets`: each frontier voxel, or the nearest spot
    behind it with room for the robot and a clear straight path) and u of
    eq. (23); the robot arrives gazing across the frontier at the unobserved
    side. Frontiers are sought in all of Γ, not only within r
    (:func:`rebuilt`). Teammates count only as obstacles on the path (ρ = 0);
    their viewpoints are ignored, as Yamauchi's robots explored independently.
    The reported utility is 1 / (1 + ϑ(x, l_s)) (ϑ of eq. 32), in ]0, 1], which
    the choice maximises.
    """
    return _nearest_frontier(rebuilt(ctx, whole_map=True))


def _nearest_frontier(ctx: SelectionContext) -> Viewpoint | None:
    targets = frontier_targets(ctx)
    if len(targets.which) == 0:
        return None
    k = int(np.argmin(targets.distance))
    i = int(targets.which[k])
    cost = float(cost_factor(targets.distance[k], ctx.r))
    if ctx.trace is not None:
        offer_runner_up(ctx, 1.0 / (1.0 + cost_factor(targets.distance, ctx.r)), k, targets.which, targets.gaze)
    terms = {"rho": float(targets.rho[k]), "cost": cost,
             "distance_m": float(targets.distance[k]), "frontier_targets": int(len(targets.which))}
    return ctx.viewpoint(i, 1.0 / (1.0 + cost), terms, gaze=targets.gaze[k])


def coverage_reduction(centres, teammates) -> np.ndarray:
    """Σ_j P(‖t − x_j‖): how much of target t the teammates' announced targets x_j will cover [2]_.

    P(d) = max(0, 1 − d / r_j): the probability that teammate j's sensor,
    of range r_j, covers a point at distance d of its target, falling
    linearly from 1 there to 0 at r_j.

    Parameters
    ----------
    centres : (N, 3) array
        Targets t, m.
    teammates : sequence of Teammate
        Their announced viewpoints Y_s_j (position x_j) and ranges r_j.
    """
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    total = np.zeros(len(centres))
    for mate in teammates:    # one term per teammate, vectorised over targets
        d = np.linalg.norm(centres - mate.pose.position, axis=1)
        total += np.clip(1.0 - d / mate.r, 0.0, None)
    return total


def utility_reduction(ctx: SelectionContext) -> Viewpoint | None:
    """Burgard et al.'s coordinated exploration [2]_: the frontier target of best utility less cost.

    t_s = argmax_{t ∈ T} [U(t) − β·ϑ(x, t)], with

    U(t) = |Z_i(Y_t) \\ O| / |V(r, α)| − Σ_j P(‖t − x_j‖),

    T the viewpoints of the frontier voxels (:func:`frontier_targets`), the
    share of a whole view (:func:`cone_voxels`) that is still unobserved in
    t's view Z_i(Y_t) (eq. 15, gazing across the frontier) less the
    reduction by the teammates' announced targets x_j
    (:func:`coverage_reduction`); ϑ is eq. (32) and β is
    ``ExploreParams.utility_cost_beta``. Only targets whose view holds an
    unobserved voxel count; a target may keep a reduced (even negative)
    utility, as every robot of [2]_ takes the best target left to it.
    """
    return _utility_reduction(rebuilt(ctx, whole_map=True))


def utility_reduction_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``utility-reduction``'s twin: the same targets and utility with no reduction by the
    teammates' announced targets."""
    return _utility_reduction(rebuilt(ctx, whole_map=True), coordinate=False)


def _utility_reduction(ctx: SelectionContext, coordinate: bool = True) -> Viewpoint | None:
    targets = frontier_targets(ctx)
    if len(targets.which) == 0:
        return None
    unobserved = (~ctx.observed).astype(np.float64)[None]
    sums, _, _ = ctx.cone_sums(unobserved, targets.which, gaze=targets.gaze)
    info = sums[:, 0] / cone_voxels(ctx)
    worth = info > 0
    if not worth.any():
        return None
    reduced = info - coverage_reduction(ctx.candidates.centres[targets.which], ctx.teammates if coordinate else ())
    cost = cost_factor(targets.distance, ctx.r)
    value = np.where(worth, reduced - ctx.params.utility_cost_beta * cost, -np.inf)
    k = int(np.argmax(value))
    i = int(targets.which[k])
    offer_runner_up(ctx, value, k, targets.which, targets.gaze)
    terms = {"information": float(info[k]), "reduction": float(info[k] - reduced[k]), "rho": float(targets.rho[k]),
             "cost": float(cost[k]), "unobserved_voxels": float(sums[k, 0])}
    return ctx.viewpoint(i, float(value[k]), terms, gaze=targets.gaze[k])


def gaze_fan(ctx: SelectionContext, n: int) -> np.ndarray:
    """``n`` gaze directions in Γ evenly spread around the circle, on axes of the context's ring."""
    ring = ctx.ring
    beta = 2 * np.pi * np.rint(np.arange(n) * ring.n / n) / ring.n
    return gaze_direction(np.outer(np.cos(beta), ring.u) + np.outer(np.sin(beta), ring.v))


def coverage(ctx: SelectionContext) -> Viewpoint | None:
    """Next-best view by coverage [3]_ under the paper's coordination: eq. (33) with coverage for the gradient.

    Y_s = argmax_{l ∈ N_Γ, a ∈ A} c(l, a)·λ_c(l, a)·ρ(x, l)·η(l, a) − κ·ϑ(x, l), with

    c(l, a) = |Z_i(Y_l, a) \\ O| / |V(r, α)|,   λ_c(l, a) = exp(−log2(b)·|Z_i(Y_l, a) ∩ W_i \\ O| / ξ),

    the share of a whole view (:func:`cone_voxels`) still unobserved (O the
    observed voxels) and the non-redundancy of eq. (29) with the mutual
    information counted in unobserved voxels (log2 b bits each, the entropy
    of an unobserved voxel) shared with the teammates' views W_i (eq. 18);
    ρ, η and ϑ are eqs. (30)-(32). The gaze a is the best of
    ``ExploreParams.coverage_gazes`` directions A evenly spread in Γ, not the
    entropy gradient's. Views are occlusion-aware (:func:`rebuilt`), show at
    least ``ExploreParams.coverage_min_share`` of a cone unobserved, and are
    taken from :func:`reachable` candidates: those of N_Γ(x, r) as in eq.
    (33), or of all Γ when none of those is worth it. The view's unobserved
    voxels are its targets: those the camera does not observe from it twice
    (outside its real field, say) are not counted again
    (:attr:`SelectionContext.ignore`), as for the views of the frontier.
    """
    return near_then_anywhere(ctx, unobserved_gain)


def coverage_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``coverage`` without its coordination: λ_c = η = 1, the teammates' announced views ignored (their
    bodies still obstacles on the way, ρ), as ``uncoordinated`` is the paper's method without it. Beside
    ``coverage`` it tells what the choice of views gains from what coordinating them does."""
    return near_then_anywhere(ctx, unobserved_gain, coordinate=False)


def information_gain(ctx: SelectionContext) -> Viewpoint | None:
    """Next-best view by expected information gain [4]_ under the paper's coordination: ``coverage``
    with, for each voxel of the view, the entropy one more scan is expected to remove from it.

    g(l, a) = Σ_{v ∈ Z_i(Y_l, a)} ΔH(C_v) / (|V(r, α)|·ΔH_0),
    λ_g(l, a) = exp(−Σ_{v ∈ Z_i(Y_l, a) ∩ W_i, ΔH(C_v) > 0} H(C_v) / ξ),

    ΔH of :meth:`entromap.VoxelMap.dense_scan_information` (ΔH_0 ≈ 1.1 bits, that of an
    unobserved voxel, so g ≤ 1 is a share of the most a whole view can gain), and λ eq. (29) with
    the mutual information of eq. (9): the entropy of the view's voxels that the teammates' views
    W_i (eq. 18) hold. An unobserved voxel weighs most, but one observed a few times still weighs a
    fraction, so the robot refines where the map is still uncertain once little is unobserved,
    where ``coverage`` has nothing left to look at. Otherwise as ``coverage`` (views, gazes,
    reachability, the least share, N_Γ(x, r) then all Γ).
    """
    return near_then_anywhere(ctx, scan_gain)


def information_gain_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``information-gain`` without its coordination (λ_g = η = 1, the teammates' announced views
    ignored, their bodies still obstacles)."""
    return near_then_anywhere(ctx, scan_gain, coordinate=False)


def information_rate(ctx: SelectionContext) -> Viewpoint | None:
    """``information-gain`` per second of the robot's cycle rather than less a cost [5]_, then the near
    views' refinement and the paper's eq. (33) once no view is worth it.

    Y_s = argmax_{l ∈ N_Γ, a ∈ A} g(l, a)·λ_g(l, a)·ρ(x, l)·η(l, a) / (1 + ‖u(x, l)‖ / d),

    g and λ_g as ``information-gain``'s, ρ and η eqs. (30)-(31), ‖u‖ the planned path's length
    and d = ``ExploreParams.rate_distance_m`` the drive that takes as long as one acquisition: a
    cycle lasts t_a·(1 + ‖u‖/d), so the view with the most information per second wins. Eq.
    (33)'s κ·ϑ hardly weighs against a view's gain (κ = 0.025 for a whole range r): the robot
    drives as long as it scans to take a slightly better view. N_Γ(x, r) first, then all Γ, as
    ``information-gain``; when no view anywhere shows ``information_min_share`` of a cone's worth,
    the map is refined from the best near view that lowers its entropy at all (``refine_near``),
    and when none does, by the entropy gradient of eq. (33) (``coordinated``).
    """
    return rate_then_gradient(ctx, coordinate=True)


def information_rate_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate`` without its coordination (λ = η = 1, the teammates' announced views
    ignored, their bodies still obstacles; then eq. 33 as ``uncoordinated``): what the choice of
    views gains, apart from what coordinating them does."""
    return rate_then_gradient(ctx, coordinate=False)


def information_rate_occluded(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate`` with η (eq. 31) replaced by the occlusion it stands for: the teammates'
    bodies at their announced viewpoints hide what lies behind them, as covered voxels do, so a
    teammate in view costs a view the information it hides rather than up to all of it (η falls to
    0 with a teammate on the line of sight, however small the part of the view it hides)."""
    return rate_then_gradient(ctx, coordinate=True, view_gain=occluded_scan_gain)


def information_rate_occluded_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate-occluded`` without its coordination: ``information-rate-uncoordinated``'s choice."""
    return rate_then_gradient(ctx, coordinate=False, view_gain=occluded_scan_gain)


def occluded_scan_gain(ctx: SelectionContext) -> ViewGain:
    """:func:`scan_gain`, hidden by the teammates' bodies in coordinated views."""
    return scan_gain(ctx)._replace(occluded=True)


def rate_then_gradient(ctx: SelectionContext, coordinate: bool, view_gain=None) -> Viewpoint | None:
    """``information-rate``'s choice (with or without its coordination): the best view per second of
    the cycle, else the best near one that lowers the entropy at all (:func:`near_refinement`), else
    eq. (33) over views of the camera's frustum; the views' gain is ``view_gain(ctx)``
    (:func:`scan_gain` by default)."""
    gain = scan_gain if view_gain is None else view_gain
    near = rebuilt(ctx)                  # one N_Γ context for both searches: its region, candidates and views
    searched = []                        # the near search's fan and scores, which its refinement reuses
    return (near_then_anywhere(ctx, gain, coordinate, rate=True, near=near, keep=searched)
            or near_refinement(near, searched, coordinate)
            or eq33_choice(framed(ctx), coordinate=coordinate))


def near_refinement(near: SelectionContext, searched: list, coordinate: bool) -> Viewpoint | None:
    """With ``ExploreParams.refine_near``, the best view of ``near`` (N_Γ(x, r) as :func:`rebuilt` makes
    it) per second of the cycle among all that are expected to lower the entropy, however little:
    once no view anywhere shows ``information_min_share`` of a cone's worth, nothing unobserved is
    worth the drive, and the map is refined where one more scan takes most from it; None without it,
    or when no near view would. ``searched`` holds the :class:`FanSearch` of ``near`` that found no view
    worth it (empty when no view was reachable): the same fan and weights, its views not scored again."""
    if not near.params.refine_near or not searched:
        return None
    search = searched[0]
    return best_of_fan(near, search._replace(gain=search.gain._replace(least_share=0.0)), coordinate, rate=True)


def framed(ctx: SelectionContext) -> SelectionContext:
    """The same context with views of the camera's frustum (``ExploreParams.visible_region``), as the
    baselines' views are (:func:`rebuilt`)."""
    return ctx.widened(ctx.search_radius, replace(ctx.params, visible_region="frustum"))


class ViewGain(NamedTuple):
    """What a view-scoring strategy gains from each voxel of a view: ``weights`` (2, *shape), dense
    float64 over the region, the voxel's gain and the bits of mutual information (eq. 9) it has with
    a teammate's view that holds it, for λ (eq. 29), 0 where no teammate will see it
    (:func:`team_weights`); ``unit``, the gain of one unobserved voxel, and the ``name`` of the view's
    share in its terms; ``least_share``, the share below which a view is not worth it; ``occluded``,
    whether the teammates' bodies hide what lies behind them from a coordinated view (instead of η,
    eq. 31: :attr:`~entromap.explore.context.SelectionContext.occluded_by_team`). One stack, summed
    over every view as it is: a whole map's is large."""
    weights: np.ndarray
    unit: float
    name: str
    least_share: float
    occluded: bool = False

    @property
    def voxels(self) -> np.ndarray:
        """The gain of each voxel of the region."""
        return self.weights[0]


def team_weights(voxels: np.ndarray, shared: np.ndarray, team: np.ndarray) -> np.ndarray:
    """A :class:`ViewGain`'s weights: ``voxels``, and ``shared`` where the teammates will see (``team``,
    dense bool: W_i of eq. 18, or more when λ weighs more than their announced views)."""
    weights = np.zeros((2, *voxels.shape))
    weights[0] = voxels
    np.copyto(weights[1], shared, where=team)
    return weights


def unobserved_gain(ctx: SelectionContext) -> ViewGain:
    """Coverage's: 1 for each voxel still unobserved (and not ignored), sharing its entropy, log2 b."""
    unobserved = ~ctx.observed & ~ctx.ignored
    return ViewGain(team_weights(unobserved, np.log2(ctx.map.bins) * unobserved, ctx.team_visible), 1.0, "coverage",
                    ctx.params.coverage_min_share)


def scan_gain(ctx: SelectionContext, team=None) -> ViewGain:
    """Information gain's: the entropy one more scan is expected to remove from each voxel, bits
    (0 where ignored), sharing its entropy H(C_l), as eq. (9) does, with the teammates' views W_i
    (eq. 18), or with ``team`` (dense bool) when λ weighs more."""
    drop = ctx.map.dense_scan_information(ctx.lo, ctx.hi)
    drop[ctx.ignored] = 0.0
    team = ctx.team_visible if team is None else team
    return ViewGain(team_weights(drop, ctx.entropy, team & (drop > 0)),
                    float(ctx.map.model.scan_information(ctx.map.bins)[0, 0]), "information",
                    ctx.params.information_min_share)


def near_then_anywhere(ctx: SelectionContext, view_gain, coordinate: bool = True, rate: bool = False,
                       near: SelectionContext | None = None, keep=None) -> Viewpoint | None:
    """The best view in N_Γ(x, r) or, when none of those is worth it, in the rest of Γ (:func:`best_view`;
    a traced choice's runner-up is then the best of the rest); ``near`` is ``rebuilt(ctx)`` when the
    caller has built it already, and ``keep`` gets the near search's :class:`FanSearch`."""
    near = rebuilt(ctx) if near is None else near
    return (best_view(near, view_gain, coordinate, rate, keep=keep)
            or best_view(rebuilt(ctx, whole_map=True), view_gain, coordinate, rate, weighed=near.candidates.index,
                         coarse_first=True))


class ViewScores(NamedTuple):
    """A fan of views at reachable candidates, scored (:func:`score_views`): candidate ``which`` gazing
    along ``gaze``; its ``share`` of a whole view's gain, λ, ρ and η (ones without coordination), the
    length of the way there (``travel``, m), and the cone ``sums`` of the gain and of the teammates'
    shared information."""
    which: np.ndarray
    gaze: np.ndarray
    share: np.ndarray
    lam: np.ndarray
    rho: np.ndarray
    eta: np.ndarray
    travel: np.ndarray
    sums: np.ndarray
    gain: ViewGain


FAN_VIEWS = 1 << 16
"""Views of a fan whose reachability is found at once: a whole-map fan's transients stay this size."""


class ViewFan(NamedTuple):
    """The reachable views of a fan of gazes (:func:`view_fan`), before their cones are walked:
    candidate ``which`` gazing along ``gazes[look]`` (the fan's few gazes (k, 3), and an index into
    them a view: a whole map's fan is large), its ρ and the length of the way there (``travel``, m)."""
    which: np.ndarray
    look: np.ndarray
    rho: np.ndarray
    travel: np.ndarray
    gazes: np.ndarray

    @property
    def gaze(self) -> np.ndarray:
        """The gaze (n, 3) of each view."""
        return self.gazes[self.look]


def view_fan(ctx: SelectionContext, weighed=None, worth=None) -> ViewFan | None:
    """Every view of a fan of gazes at each reachable candidate, or None when none is reachable; not at
    the candidates ``weighed`` (global indices (n, 3)), nor where ``worth(which, axes)`` (the views'
    candidates and ring axes -> bool) is False."""
    fan = gaze_fan(ctx, ctx.params.coverage_gazes)
    axes = ctx.gaze_axes(fan)
    fresh = np.arange(len(ctx.candidates.index))
    if weighed is not None:
        fresh = fresh[~np.isin(pack_keys(ctx.candidates.index), pack_keys(weighed))]
    fresh = fresh[ctx.may_reach(fresh)]                 # no way to any of their views: not bounded nor planned
    parts, step = [], max(1, FAN_VIEWS // len(fan))
    for start in range(0, len(fresh), step):            # a part at a time: a fan may span all of Γ
        which = np.repeat(fresh[start:start + step], len(fan))
        look = np.tile(np.arange(len(fan), dtype=np.uint16), len(which) // len(fan))
        if worth is not None:
            on = worth(which, axes[look])
            which, look = which[on], look[on]
        keep, rho, travel = reachable_ways(ctx, which, fan[look])
        parts.append((which[keep], look[keep], rho[keep], travel[keep]))
    if not any(len(p[0]) for p in parts):
        return None
    return ViewFan(*(np.concatenate(column) for column in zip(*parts)), gazes=fan)


def score_fan(ctx: SelectionContext, fan: ViewFan, gain: ViewGain, coordinate: bool = True, part=None) -> ViewScores:
    """The views ``part`` (indices into ``fan``; all by default) scored by the cone sum of ``gain`` as a
    share of a whole view of unobserved voxels, with λ and η (ones without coordination)."""
    part = np.arange(len(fan.which)) if part is None else np.asarray(part, dtype=np.int64)
    which, gaze = fan.which[part], fan.gazes[fan.look[part]]
    occluded = coordinate and gain.occluded
    sums, flags, _ = ctx.cone_sums(gain.weights, which, gaze=gaze, blocked=ctx.occluded_by_team if occluded else None)
    if coordinate:
        lam = non_redundancy(sums[:, 1], ctx.params.xi_bits)
        eta = np.ones(len(which)) if occluded else ctx.interference(flags, which, gaze=gaze)
    else:
        lam = eta = np.ones(len(which))
    share = sums[:, 0] / (cone_voxels(ctx) * gain.unit)
    return ViewScores(which, gaze, share, lam, fan.rho[part], eta, fan.travel[part], sums, gain)


def score_views(ctx: SelectionContext, view_gain, coordinate: bool = True, weighed=None) -> ViewScores | None:
    """Every view of a fan of gazes at each reachable candidate (:func:`view_fan`), scored by
    :func:`score_fan` with the :class:`ViewGain` ``view_gain(ctx)``, or None when none is reachable."""
    fan = view_fan(ctx, weighed)
    return None if fan is None else score_fan(ctx, fan, view_gain(ctx), coordinate)


def view_rate(views: ViewScores, travel, rate_distance_m: float) -> np.ndarray:
    """The information per second of each view's cycle, g·λ·ρ·η / (1 + ‖u‖ / d), for ways ``travel``, m."""
    return views.share * views.lam * views.rho * views.eta / (1.0 + travel / rate_distance_m)


def view_values(ctx: SelectionContext, views: ViewScores, rate: bool) -> np.ndarray:
    """What a view-scoring strategy maximises: the rate of :func:`view_rate`, or eq. (33)'s utility
    with the share for the gradient; −inf for views showing less than their gain's least share
    (``ExploreParams.coverage_min_share`` or ``information_min_share``)."""
    if rate:
        u = view_rate(views, views.travel, ctx.params.rate_distance_m)
    else:
        u = utility(views.share, views.lam, views.rho, views.eta, cost_factor(views.travel, ctx.r),
                    ctx.params.kappa)
    u[views.share < views.gain.least_share] = -np.inf
    return u


class FanSearch(NamedTuple):
    """A search of a fan of views (:func:`best_view`): its ``gain``, the ``fan``, the views' ``bounds``
    (:func:`view_bounds`) and the views ``scored``, as (indices into the fan, their :class:`ViewScores`).
    None of these depends on the gain's least share, so a second search of the fan with another reuses
    them all."""
    gain: ViewGain
    fan: ViewFan
    bounds: ViewScores
    scored: list


def best_view(ctx: SelectionContext, view_gain, coordinate: bool = True, rate: bool = False, weighed=None,
              coarse_first: bool = False, keep=None) -> Viewpoint | None:
    """The best view of :func:`view_fan`, by rate or by eq. (33)'s utility (:func:`view_values`); not at
    the candidates ``weighed``, whose views were weighed and found wanting already (in N_Γ: their
    regions hold their whole cones, so their utilities are the same here). Views are scored best
    bound first (:func:`best_of_fan`). With ``coarse_first`` (a whole map's search, where most views
    may show too little), views a coarse bound puts below the gain's least share are left out before
    their ways are found. ``keep`` (a list) gets the search's :class:`FanSearch` when a view is reachable."""
    gain = view_gain(ctx)
    sat = summed_volume(gain.voxels)
    fan = view_fan(ctx, weighed, worth_walking(ctx, gain, sat) if coarse_first else None)
    if fan is None:
        return None
    search = FanSearch(gain, fan, view_bounds(ctx, fan, gain, sat), [])
    if keep is not None:
        keep.append(search)
    return best_of_fan(ctx, search, coordinate, rate)


def best_of_fan(ctx: SelectionContext, search: FanSearch, coordinate: bool, rate: bool) -> Viewpoint | None:
    """The best view of ``search``'s fan by its gain, or None when none is worth it: views are scored best
    bound first (:func:`~entromap.explore.bound.best_first`), the choice of scoring them all; those
    ``search`` scored already are bounded by their exact values and not scored again. ``search.scored``
    gets the views scored."""
    fan, gain, scored = search.fan, search.gain, search.scored
    bounds = view_values(ctx, search.bounds._replace(gain=gain), rate)
    exact = np.zeros(len(bounds), dtype=bool)
    for part, views in scored:                          # the same weights: the same scores
        bounds[part], exact[part] = view_values(ctx, views._replace(gain=gain), rate), True

    def evaluate(part):                                 # best_first only reads the bounds: a gather copies them
        values, fresh = bounds[part], part[~exact[part]]
        if len(fresh):
            scored.append((fresh, score_fan(ctx, fan, gain, coordinate, fresh)))
            values[~exact[part]] = view_values(ctx, scored[-1][1], rate)
        return values
    u = best_first(bounds, evaluate, places=1 if ctx.trace is None else 2)
    k = int(np.argmax(u))
    if u[k] <= 0:
        return None
    if ctx.trace is not None:                        # the fan's gazes gathered only to trace
        offer_runner_up(ctx, u, k, fan.which, fan.gaze)
    part, views = next((part, views) for part, views in scored if k in part)
    j = int(np.flatnonzero(part == k)[0])
    return view_of(ctx, views._replace(gain=gain), j, float(u[k]), {"cost": float(cost_factor(views.travel[j], ctx.r))})


def worth_walking(ctx: SelectionContext, gain: ViewGain, sat: np.ndarray):
    """For :func:`view_fan`: whether views (their candidates and ring axes) may show ``gain``'s least
    share, by a coarse bound (:data:`~entromap.explore.bound.COARSE_BLOCK`) of their cone sums over
    ``sat``, the gain's :func:`summed_volume`; None (all may) when the least share is 0. The views it
    drops are worth −inf (:func:`view_values`), so the choice stays."""
    if gain.least_share <= 0:
        return None
    unit = cone_voxels(ctx) * gain.unit

    def worth(which, axes):                             # as shares, as view_values compares them
        table = ctx.views.cone_table(np.unique(axes))
        bound = cone_bounds(table, sat, ctx.candidates.local, axes, which=which, block=COARSE_BLOCK)
        return bound / unit >= gain.least_share
    return worth


def view_bounds(ctx: SelectionContext, fan: ViewFan, gain: ViewGain, sat: np.ndarray | None = None) -> ViewScores:
    """The views of ``fan`` with upper bounds for their shares (the gain summed over the box that bounds
    each cone, :func:`~entromap.explore.bound.cone_bounds`) and λ = η = 1: their values bound those of
    :func:`score_fan`, as λ, η <= 1 and the gain is never negative; without gazes (the fan holds them) or
    sums. ``sat``: the gain's :func:`summed_volume`, when the caller has it."""
    axes = ctx.gaze_axes(fan.gazes)[fan.look]
    table = ctx.views.cone_table(axes)                   # the one table every view's walk uses
    sat = summed_volume(gain.voxels) if sat is None else sat
    ubound = cone_bounds(table, sat, ctx.candidates.local, axes, which=fan.which)
    ones = np.ones(len(fan.which))
    return ViewScores(fan.which, None, ubound / (cone_voxels(ctx) * gain.unit), ones, fan.rho, ones,
                      fan.travel, None, gain)


def view_of(ctx: SelectionContext, views: ViewScores, k: int, value: float, terms: dict) -> Viewpoint:
    """The Viewpoint of view ``k`` of ``views``, of utility ``value``, with its terms and ``terms``."""
    sums, unit = views.sums, views.gain.unit
    # the view's gain and its mutual information in unobserved voxels' worth (coverage: their number)
    terms = {views.gain.name: float(views.share[k]), "lambda": float(views.lam[k]), "rho": float(views.rho[k]),
             "eta": float(views.eta[k]), **terms, "unobserved_voxels": float(sums[k, 0] / unit),
             "shared_unobserved_voxels": float(sums[k, 1] / np.log2(ctx.map.bins)),
             "mutual_information": float(sums[k, 1])}
    i = int(views.which[k])
    unobserved = ~ctx.observed & ~ctx.ignored
    return ctx.viewpoint(i, value, terms, gaze=views.gaze[k], targets=ctx.view_keys(i, views.gaze[k], unobserved))
