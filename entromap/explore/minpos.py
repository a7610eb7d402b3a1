"""Beyond the paper: robots leaving one door fan out to the views fewest teammates reach sooner
(strategy ``"information-rate-minpos"``, after Bautin, Simonin & Charpillet's MinPos [1]_).

λ (eq. 29) over a teammate's one pending view only keeps two robots off the same view; a team that
enters through one door still moves as a clump, each taking the best view beside the others'. In
MinPos [1]_ a robot ranks every frontier target t by how many teammates stand nearer to it, on
path cost, than it does, and goes to a target of least rank (the nearest of those): robots near
one another take targets on their own sides, a robot alone in a wing keeps it, and no robot waits
for a target a teammate will reach first. Here (:func:`view_ranks`)

- the targets are ``information-rate``'s views (``score_views``: a fan of gazes at each reachable
  candidate, with λ, η and ρ), worth it when their rate (g·λ·ρ·η / (1 + ‖u‖/d)) is positive and
  they show ``information_min_share`` of a cone;
- robot i reaches view t after V_t^i (``team_travel``: ways over this robot's traversability
  grid), this robot from where it stands; a teammate announced a viewpoint it is driving to, so
  it reaches t after the rest of that drive, its acquisition there (worth ``rate_distance_m`` of
  driving) and the way on from it (:func:`teammate_arrival`);
- rank(t) = |{j ≠ i : arrival_j(t) < V_t^i}|, and the robot takes the view of best rate among
  the views of least rank (:func:`least_rank_view`), [1]_'s nearest target of least rank with
  ``information-rate``'s rate for its distance.

Views within r (N_Γ(x, r)) come first, as ``information-rate``'s: the robot looks in all Γ only
when none of them is worth it or of rank 0. Alone, every rank is 0 and the robot chooses as
``information-rate``; when no view anywhere is worth it, eq. (33) (``coordinated``).
``"information-rate-minpos-uncoordinated"`` is its twin without teammates: the same views of
rank 0, which is ``information-rate-uncoordinated``'s choice.

References
----------
.. [1] A. Bautin, O. Simonin and F. Charpillet, "MinPos: a novel frontier allocation algorithm for
   multi-robot exploration", Proc. ICIRA 2012, LNCS 7507, Springer, pp. 496-508.
"""
from __future__ import annotations

import numpy as np

from entromap.explore.assignment import team_starts, team_travel
from entromap.explore.baselines import ViewScores, rate_then_gradient, rebuilt, scan_gain, score_views, view_of, view_rate
from entromap.explore.context import SelectionContext
from entromap.explore.cost import cost_factor
from entromap.explore.selection import eq33_choice, offer_runner_up
from entromap.explore.viewpoint import Viewpoint


def information_rate_minpos(ctx: SelectionContext) -> Viewpoint | None:
    """The view of best rate among those fewest teammates reach sooner [1]_ (see the module), else eq. (33)."""
    if not ctx.teammates:
        return rate_then_gradient(ctx, coordinate=True)
    near = rebuilt(ctx)
    return (least_rank_view(near, only_rank=0) or least_rank_view(rebuilt(ctx, whole_map=True))
            or eq33_choice(ctx, coordinate=True))


def information_rate_minpos_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate-minpos`` without teammates (every rank 0, λ = η = 1):
    ``information-rate-uncoordinated``'s choice, the teammates' bodies still obstacles on the way."""
    return rate_then_gradient(ctx, coordinate=False)


def teammate_arrival(ctx: SelectionContext, travel: np.ndarray) -> np.ndarray:
    """(teammates, views): how far each teammate is from each view in driving, m: the rest of its
    drive to its announced viewpoint (straight, from where it stood as it announced), its
    acquisition there (``rate_distance_m``, the drive that takes as long) and ``travel`` (teammates,
    views), its way on from that viewpoint."""
    starts = team_starts(ctx)[1:]
    rest = np.array([np.linalg.norm(start - mate.position) for start, mate in zip(starts, ctx.teammates)])
    return travel + (rest + ctx.params.rate_distance_m)[:, None]


def view_ranks(ctx: SelectionContext, views: ViewScores) -> tuple[np.ndarray, np.ndarray]:
    """MinPos's rank of each view [1]_, the number of teammates that reach it before this robot does,
    and this robot's way there, m (``team_travel``'s first row)."""
    travel = team_travel(ctx, views)
    arrival = teammate_arrival(ctx, travel[1:])
    return (arrival < travel[0]).sum(axis=0), travel[0]


def least_rank_view(ctx: SelectionContext, only_rank: int | None = None) -> Viewpoint | None:
    """The view of best rate among the worth views of least rank (:func:`view_ranks`), or None when no
    view is worth it (or, with ``only_rank``, none of that rank is)."""
    views = score_views(ctx, scan_gain, coordinate=True)
    if views is None:
        return None
    rate = view_rate(views, views.travel, ctx.params.rate_distance_m)
    worth = (rate > 0) & (views.share >= views.gain.least_share)
    if not worth.any():
        return None
    rank, own_travel = view_ranks(ctx, views)
    least = int(rank[worth].min())
    if only_rank is not None and least != only_rank:
        return None
    u = np.where(worth & (rank == least), rate, -np.inf)
    k = int(np.argmax(u))
    offer_runner_up(ctx, u, k, views.which, views.gaze)
    terms = {"cost": float(cost_factor(views.travel[k], ctx.r)), "rank": float(least),
             "best_rate": float(rate[worth].max()), "own_travel_m": float(own_travel[k])}
    return view_of(ctx, views, k, float(u[k]), terms)
