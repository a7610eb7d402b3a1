"""Baseline strategies from the field, on the same interface as the paper's (issue 6).

Three strategies, registered on ``import entromap.explore``, to compare the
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

Each works on the robot's :class:`~entromap.explore.context.SelectionContext`
and picks a voxel of the sensor's motion plane Γ (eq. 24) and a gaze in it;
the frontier methods search all of Γ, coverage its neighbourhood N_Γ(x, r)
first. Each returns None when nothing positive remains. All three see the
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
"""
from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from entromap.explore.context import SelectionContext
from entromap.explore.gradient import gaze_direction
from entromap.explore.nonredundancy import non_redundancy
from entromap.explore.plane import project_on_plane
from entromap.explore.selection import register_strategy, utility
from entromap.explore.viewpoint import Viewpoint

FREE_BELOW = 0.5
"""E[C] below which an observed voxel is known free (the occupancy threshold of the map scores)."""

CLEAR_RHO = 0.5
"""A target is reachable when ρ (eq. 30) is at least this: the straight sweep to it
crosses no voxel believed covered (E[C] > 0.5), only free or unobserved ones, and
no teammate's body (ρ = 0)."""

# In-plane grid neighbours of a voxel (4-connectivity on a level Γ).
_NEIGHBOURS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=np.int64)


class Frontiers(NamedTuple):
    """Frontier voxels among the candidates, with the gaze towards the unobserved side."""

    which: np.ndarray   # (n,) candidate numbers (rows of ctx.candidates)
    gaze: np.ndarray    # (n, 3) unit directions in Γ


def frontiers(ctx: SelectionContext) -> Frontiers:
    """Frontier voxels on Γ: known free candidates with an unobserved grid neighbour in the plane.

    A candidate l is a frontier voxel when it has been observed with
    E[C_l] < 0.5 and one of its four horizontal neighbours l ± x̂, l ± ŷ has
    not been observed [1]_. Its gaze is the mean direction to those
    neighbours, projected on Γ; where they cancel (unobserved on opposite
    sides) it is the candidate's :attr:`~SelectionContext.gaze`.
    """
    loc = ctx.candidates.local
    at = tuple(loc.T)
    known_free = ctx.observed[at] & (ctx.expected_coverage[at] < FREE_BELOW)
    # The region reaches r beyond the farthest candidate, so padding only stands in
    # for neighbours beyond the grid's bounds, which are no voxels.
    unknown = np.pad(~ctx.observed, ((1, 1), (1, 1), (0, 0)), constant_values=False)
    nb = loc[:, None, :] + _NEIGHBOURS[None] + np.array([1, 1, 0])
    beside = unknown[nb[..., 0], nb[..., 1], nb[..., 2]]                  # (N, 4)
    which = np.flatnonzero(known_free & beside.any(axis=1))
    toward = gaze_direction(project_on_plane(beside[which] @ _NEIGHBOURS, ctx.p, ctx.q))
    undefined = ~toward.any(axis=1)
    toward[undefined] = ctx.gaze[which[undefined]]
    return Frontiers(which, toward)


def reachable(ctx: SelectionContext, which) -> tuple[np.ndarray, np.ndarray]:
    """Which candidates ``which`` the baselines may go to, and their ρ (eq. 30, teammates as obstacles).

    A target is reachable when the body swept along the straight path to it
    (``body_radius + standoff_m`` of the context's parameters, as in ρ)
    meets no probably covered voxel, no teammate and nothing beyond the
    bounds: ρ >= :data:`CLEAR_RHO`. What the body already overlaps where it
    stands (covered voxels, a teammate's announced body) is let pass, so that
    a robot closer than the standoff to an obstacle or a teammate can leave.
    """
    which = np.asarray(which, dtype=np.int64)
    if len(which) == 0:
        return np.zeros(0, dtype=bool), np.zeros(0)
    x = ctx.pose.position
    cx = (np.arange(ctx.shape[0]) + ctx.lo[0] + 0.5) * ctx.voxel_size
    cy = (np.arange(ctx.shape[1]) + ctx.lo[1] + 0.5) * ctx.voxel_size
    here = (cx[:, None] - x[0]) ** 2 + (cy[None, :] - x[1]) ** 2 <= ctx.clearance_radius ** 2
    coverage = np.where(here[:, :, None], np.minimum(ctx.expected_coverage, FREE_BELOW), ctx.expected_coverage)
    bodies = np.where(here[:, :, None], 0, ctx.team_bodies)
    rho = ctx.reachability(which, teammates=True, coverage=coverage, bodies=bodies)
    return rho >= CLEAR_RHO, rho


class Targets(NamedTuple):
    """Viewpoints from which the robot looks at frontier voxels."""

    which: np.ndarray      # (n,) candidate numbers of the viewpoints
    gaze: np.ndarray       # (n, 3) unit gazes in Γ, at the frontier's unobserved side
    frontier: np.ndarray   # (n,) candidate numbers of the frontier voxels they look at
    rho: np.ndarray        # (n,) ρ (eq. 30) of the path to each viewpoint


def frontier_targets(ctx: SelectionContext) -> Targets:
    """Where to look at each frontier voxel from: itself, or the nearest reachable spot behind it.

    For frontier voxel f (:func:`frontiers`) with gaze ĝ, the viewpoint is the
    first of the candidates at w(f) − d·ĝ, d = 0, ε, 2ε, … up to the body's
    diameter, that is :func:`reachable`: the robot drives to the frontier,
    stopping short where it has no room, and looks across it. Frontiers with
    no such viewpoint, or hidden from it behind a probably covered voxel
    (:func:`clear_sight`), are left out.
    """
    found = frontiers(ctx)
    back = np.arange(int(np.floor(2 * ctx.clearance_radius / ctx.voxel_size + 1e-9)) + 1) * ctx.voxel_size
    spots = ctx.candidates.centres[found.which][:, None, :] - back[None, :, None] * found.gaze[:, None, :]
    number = candidate_at(ctx, spots.reshape(-1, 3)).reshape(len(found.which), len(back))
    uniq = np.unique(number[number >= 0])
    ok_u, rho_u = reachable(ctx, uniq)
    at = np.searchsorted(uniq, np.maximum(number, 0))
    ok = (number >= 0) & ok_u[np.minimum(at, len(uniq) - 1)] if len(uniq) else np.zeros(number.shape, dtype=bool)
    rows = np.flatnonzero(ok.any(axis=1))
    which = number[rows, np.argmax(ok[rows], axis=1)]
    # Backing off must not put a probably covered voxel between the robot and the frontier
    # (a stray free voxel inside an obstacle makes a frontier no viewpoint can see).
    seen = clear_sight(ctx, ctx.candidates.centres[which], ctx.candidates.centres[found.which[rows]])
    rows, which = rows[seen], which[seen]
    return Targets(which, found.gaze[rows], found.which[rows], rho_u[np.searchsorted(uniq, which)])


def clear_sight(ctx: SelectionContext, starts, ends) -> np.ndarray:
    """Whether each segment from ``starts`` to ``ends`` (N, 3) crosses no probably covered voxel (E[C] > 1/2).

    The segments are sampled every quarter voxel; points outside the
    context's region count as blocking.
    """
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
    if len(starts) == 0:
        return np.zeros(0, dtype=bool)
    n = max(int(np.ceil(4 * np.linalg.norm(ends - starts, axis=1).max() / ctx.voxel_size)), 1)
    t = np.arange(1, n + 1) / n
    pts = starts[:, None, :] + t[None, :, None] * (ends - starts)[:, None, :]
    loc, inside = _in_region(ctx, pts.reshape(-1, 3))
    covered = np.ones(len(loc), dtype=bool)
    covered[inside] = ctx.expected_coverage[tuple(loc[inside].T)] > FREE_BELOW
    return ~covered.reshape(len(starts), n).any(axis=1)


def candidate_at(ctx: SelectionContext, points) -> np.ndarray:
    """The candidate number of the voxel holding each point (N, 3), or −1 where that is no candidate."""
    lookup = np.full(ctx.shape, -1, dtype=np.int64)
    lookup[tuple(ctx.candidates.local.T)] = np.arange(len(ctx.candidates.index))
    loc, inside = _in_region(ctx, points)
    out = np.full(len(loc), -1, dtype=np.int64)
    out[inside] = lookup[tuple(loc[inside].T)]
    return out


def _in_region(ctx: SelectionContext, points) -> tuple[np.ndarray, np.ndarray]:
    """Indices into the context's dense arrays of the voxels holding ``points`` (N, 3), and which lie inside."""
    loc = ctx.grid.index(np.asarray(points, dtype=np.float64).reshape(-1, 3)) - ctx.lo
    return loc, np.all((loc >= 0) & (loc < np.array(ctx.shape)), axis=1)


def cone_voxels(ctx: SelectionContext) -> float:
    """|V(r, α)| / ε³: the number of voxels of a whole visible cone (eq. 12), (2π/3)(1 − cos α)(r/ε)³.

    Dividing a count of voxels in a view by it gives a share in [0, 1] (a
    view clipped by the mapped volume holds fewer), the scale of the paper's
    normalised gradient (eq. 27) against which κ (eq. 33) is set.
    """
    return 2.0 * np.pi / 3.0 * (1.0 - np.cos(ctx.alpha)) * (ctx.r / ctx.voxel_size) ** 3


def map_radius(m, position) -> float:
    """Distance from ``position`` to the farthest corner of a bounded map's volume, or to the
    farthest observed voxel of an unbounded one, m: a search radius that covers the whole map."""
    x = np.asarray(position, dtype=np.float64)
    if m.grid.bounds is not None:
        corners = np.array(np.meshgrid(*m.grid.bounds.T, indexing="ij")).reshape(3, -1).T
    else:
        corners = m.grid.center(m.observed_indices())
    return float(np.linalg.norm(corners - x, axis=1).max(initial=0.0)) + m.voxel_size


def rebuilt(ctx: SelectionContext, whole_map: bool = False) -> SelectionContext:
    """The same selection problem as the baselines see it.

    - Views are occlusion-aware (``ExploreParams.occlusion_aware``): the
      baselines count the unobserved voxels a view will see, so a voxel hidden
      behind a probably covered one (the inside of a box, which no view ever
      observes) must not count, whatever the paper's method is configured with.
    - With ``whole_map``, candidates are sought in all of Γ (:func:`map_radius`),
      as the frontier methods [1]_, [2]_ take frontiers anywhere in the map.
    """
    params = ctx.params
    radius = max(ctx.r, map_radius(ctx.map, ctx.pose.position)) if whole_map else ctx.search_radius
    params = replace(params, occlusion_aware=True)
    return SelectionContext(ctx.map, ctx.pose, ctx.r, ctx.alpha, ctx.teammates, params, search_radius=radius)


@register_strategy("nearest-frontier")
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
    k = int(np.argmin(ctx.candidates.distance[targets.which]))
    i = int(targets.which[k])
    terms = {"rho": float(targets.rho[k]), "cost": float(ctx.cost[i]),
             "distance_m": float(ctx.candidates.distance[i]), "frontier_targets": int(len(targets.which))}
    return ctx.viewpoint(i, 1.0 / (1.0 + float(ctx.cost[i])), terms, gaze=targets.gaze[k])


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


@register_strategy("utility-reduction")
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


def _utility_reduction(ctx: SelectionContext) -> Viewpoint | None:
    targets = frontier_targets(ctx)
    if len(targets.which) == 0:
        return None
    unobserved = (~ctx.observed).astype(np.float64)[None]
    sums, _, _ = ctx.cone_sums(unobserved, targets.which, gaze=targets.gaze)
    info = sums[:, 0] / cone_voxels(ctx)
    worth = info > 0
    if not worth.any():
        return None
    reduced = info - coverage_reduction(ctx.candidates.centres[targets.which], ctx.teammates)
    value = np.where(worth, reduced - ctx.params.utility_cost_beta * ctx.cost[targets.which], -np.inf)
    k = int(np.argmax(value))
    i = int(targets.which[k])
    terms = {"information": float(info[k]), "reduction": float(info[k] - reduced[k]), "rho": float(targets.rho[k]),
             "cost": float(ctx.cost[i]), "unobserved_voxels": float(sums[k, 0])}
    return ctx.viewpoint(i, float(value[k]), terms, gaze=targets.gaze[k])


def gaze_fan(ctx: SelectionContext, n: int) -> np.ndarray:
    """``n`` gaze directions in Γ evenly spread around the circle, on axes of the context's ring."""
    ring = ctx.ring
    beta = 2 * np.pi * np.rint(np.arange(n) * ring.n / n) / ring.n
    return gaze_direction(np.outer(np.cos(beta), ring.u) + np.outer(np.sin(beta), ring.v))


@register_strategy("coverage")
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
    (33), or of all Γ when none of those is worth it.
    """
    return _best_coverage(rebuilt(ctx)) or _best_coverage(rebuilt(ctx, whole_map=True))


def _best_coverage(ctx: SelectionContext) -> Viewpoint | None:
    keep, rho = reachable(ctx, np.arange(len(ctx.candidates.index)))
    cand = np.flatnonzero(keep)
    if len(cand) == 0:
        return None
    fan = gaze_fan(ctx, ctx.params.coverage_gazes)
    which = np.repeat(cand, len(fan))
    gaze = np.tile(fan, (len(cand), 1))
    unobserved = ~ctx.observed
    weights = np.stack([unobserved, unobserved & ctx.team_visible]).astype(np.float64)
    sums, flags, _ = ctx.cone_sums(weights, which, gaze=gaze)
    lam = non_redundancy(np.log2(ctx.map.bins) * sums[:, 1], ctx.params.xi_bits)
    eta = ctx.interference(flags, which, gaze=gaze)
    share = sums[:, 0] / cone_voxels(ctx)
    u = utility(share, lam, np.repeat(rho[cand], len(fan)), eta, ctx.cost[which], ctx.params.kappa)
    u[share < ctx.params.coverage_min_share] = -np.inf
    k = int(np.argmax(u))
    if u[k] <= 0:
        return None
    i = int(which[k])
    terms = {"coverage": float(share[k]), "lambda": float(lam[k]), "rho": float(rho[i]), "eta": float(eta[k]),
             "cost": float(ctx.cost[i]), "unobserved_voxels": float(sums[k, 0]),
             "shared_unobserved_voxels": float(sums[k, 1])}
    return ctx.viewpoint(i, float(u[k]), terms, gaze=gaze[k])
