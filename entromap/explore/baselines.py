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

Each works on the robot's :class:`~entromap.explore.context.SelectionContext`:
candidates are the voxels of N_Γ(x, r) (eq. 24), so a target lies on the
sensor's motion plane Γ within the range r of the robot, and it is reached
along the straight path of eq. (30). Each returns None when nothing positive
remains.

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
"""A frontier is reachable when ρ (eq. 30) is at least this: the straight sweep to it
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
    # Candidates lie within r of the robot and the region reaches 2r, so padding
    # only stands in for neighbours beyond the grid's bounds, which are no voxels.
    unknown = np.pad(~ctx.observed, ((1, 1), (1, 1), (0, 0)), constant_values=False)
    nb = loc[:, None, :] + _NEIGHBOURS[None] + np.array([1, 1, 0])
    beside = unknown[nb[..., 0], nb[..., 1], nb[..., 2]]                  # (N, 4)
    which = np.flatnonzero(known_free & beside.any(axis=1))
    toward = gaze_direction(project_on_plane(beside[which] @ _NEIGHBOURS, ctx.p, ctx.q))
    undefined = ~toward.any(axis=1)
    toward[undefined] = ctx.gaze[which[undefined]]
    return Frontiers(which, toward)


def _reachable(ctx: SelectionContext, found: Frontiers) -> tuple[Frontiers, np.ndarray]:
    """The frontiers whose straight path is clear (ρ >= CLEAR_RHO, teammates as obstacles), and their ρ."""
    if len(found.which) == 0:
        return found, np.zeros(0)
    rho = ctx.reachability(found.which, teammates=True)
    keep = rho >= CLEAR_RHO
    return Frontiers(found.which[keep], found.gaze[keep]), rho[keep]


def cone_voxels(ctx: SelectionContext) -> float:
    """|V(r, α)| / ε³: the number of voxels of a whole visible cone (eq. 12), (2π/3)(1 − cos α)(r/ε)³.

    Dividing a count of voxels in a view by it gives a share in [0, 1] (a
    view clipped by the mapped volume holds fewer), the scale of the paper's
    normalised gradient (eq. 27) against which κ (eq. 33) is set.
    """
    return 2.0 * np.pi / 3.0 * (1.0 - np.cos(ctx.alpha)) * (ctx.r / ctx.voxel_size) ** 3


def line_of_sight(ctx: SelectionContext) -> SelectionContext:
    """The same selection problem with occlusion-aware views (``ExploreParams.occlusion_aware``).

    The baselines count the unobserved voxels a view will see, so a voxel
    hidden behind a probably covered one (such as the inside of a box, which
    no view ever observes) must not count, whatever the paper's method is
    configured with.
    """
    if ctx.params.occlusion_aware:
        return ctx
    return SelectionContext(ctx.map, ctx.pose, ctx.r, ctx.alpha, ctx.teammates,
                            replace(ctx.params, occlusion_aware=True))


@register_strategy("nearest-frontier")
def nearest_frontier(ctx: SelectionContext) -> Viewpoint | None:
    """Yamauchi's frontier-based exploration [1]_: the nearest reachable frontier voxel.

    l_s = argmin_{l ∈ F, ρ(x, l) >= 1/2} ‖u(x, l)‖, with F the frontier voxels
    of :func:`frontiers` and u of eq. (23); the robot arrives gazing at the
    unobserved side. Teammates count only as obstacles on the path (ρ = 0);
    their viewpoints are ignored, as Yamauchi's robots explored independently.
    The reported utility is 1 − ϑ(x, l_s) (eq. 32), which the choice maximises.
    """
    found, rho = _reachable(ctx, frontiers(ctx))
    if len(found.which) == 0:
        return None
    k = int(np.argmin(ctx.candidates.distance[found.which]))
    i = int(found.which[k])
    terms = {"rho": float(rho[k]), "cost": float(ctx.cost[i]), "distance_m": float(ctx.candidates.distance[i]),
             "frontier_voxels": int(len(found.which))}
    return ctx.viewpoint(i, 1.0 - float(ctx.cost[i]), terms, gaze=found.gaze[k])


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

    t_s = argmax_{t ∈ F, ρ(x, t) >= 1/2} [U(t) − β·ϑ(x, t)], with

    U(t) = |Z_i(Y_t) \\ O| / |V(r, α)| − Σ_j P(‖t − x_j‖),

    the share of a whole view (:func:`cone_voxels`) that is still unobserved
    in t's view Z_i(Y_t) (eq. 15, gazing at the unobserved side) less the
    reduction by the teammates' announced targets x_j
    (:func:`coverage_reduction`); ϑ is eq. (32) and β is
    ``ExploreParams.utility_cost_beta``. Only targets whose view holds an
    unobserved voxel count; a target may keep a reduced (even negative)
    utility, as every robot of [2]_ takes the best target left to it.
    """
    ctx = line_of_sight(ctx)
    found, rho = _reachable(ctx, frontiers(ctx))
    if len(found.which) == 0:
        return None
    unobserved = (~ctx.observed).astype(np.float64)[None]
    sums, _, _ = ctx.cone_sums(unobserved, found.which, gaze=found.gaze)
    info = sums[:, 0] / cone_voxels(ctx)
    worth = info > 0
    if not worth.any():
        return None
    reduced = info - coverage_reduction(ctx.candidates.centres[found.which], ctx.teammates)
    value = np.where(worth, reduced - ctx.params.utility_cost_beta * ctx.cost[found.which], -np.inf)
    k = int(np.argmax(value))
    i = int(found.which[k])
    terms = {"information": float(info[k]), "reduction": float(info[k] - reduced[k]), "rho": float(rho[k]),
             "cost": float(ctx.cost[i]), "unobserved_voxels": float(sums[k, 0])}
    return ctx.viewpoint(i, float(value[k]), terms, gaze=found.gaze[k])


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
    entropy gradient's.
    """
    ctx = line_of_sight(ctx)
    rho = ctx.reachability(None, teammates=True)
    cand = np.flatnonzero(rho >= CLEAR_RHO)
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
