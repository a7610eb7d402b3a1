"""Beyond the paper: the team assigns its robots to distinct views on path cost (strategy
``"information-rate-assigned"``, after Burgard, Moors, Stachniss & Schneider 2005 [1]_).

λ (eq. 29) over a teammate's one pending view W_j hardly changes a choice: the robots share nearly
all their measurements, and a pending view is a few per cent of the floor for a few seconds. The
field coordinates where that is too weak by *assigning* targets to robots [1]_: every target t has
a utility U_t, every robot i a cost V_t^i of reaching it, and the team takes the assignment of
robots to distinct targets that maximises the sum of what each robot gains. Here

- the targets T are the views of ``information-rate`` anywhere in Γ (``score_views``: a fan of
  gazes at each reachable candidate), U_t = g·λ·η of the view's expected information gain (ρ,
  eq. 30, weighs the straight way from this robot alone; each robot's way stands for it), thinned
  to views that see apart (:func:`distinct_views`): two robots never take views of the same space;
- V_t^i is the length of robot i's way to t on this robot's traversability grid, from where it
  stands for itself and from each teammate's announced viewpoint (where it stands when it next
  chooses) for the teammates (:func:`team_travel`);
- robot i gains U_t / (1 + V_t^i / d) from t: ``information-rate``'s information per second of a
  cycle (d = ``rate_distance_m``) in place of [1]_'s U_t − β·V_t^i;
- the assignment maximising the team's total gain is solved exactly by the Hungarian method [1]_,
  [2]_ (``scipy.optimize.linear_sum_assignment``, :func:`own_target`), and the robot takes its own.

The coordination is distributed: every robot solves the assignment on its own map with its
teammates' last announcements and follows its own row; there is no central planner, no random
draw, and ties fall to an order on the floor every robot draws alike (:func:`team_order`,
:func:`distinct_views`). A robot left without a target (more robots than targets) takes its best
target not given to a teammate. Alone, the robot chooses as ``information-rate`` does; when no
view anywhere is worth it, eq. (33) (``coordinated``). ``"information-rate-assigned-uncoordinated"``
is its twin without teammates: ``information-rate-uncoordinated``'s choice.

References
----------
.. [1] W. Burgard, M. Moors, C. Stachniss and F. E. Schneider, "Coordinated multi-robot
   exploration", IEEE Trans. Robotics 21(3), 2005, pp. 376-386.
.. [2] H. W. Kuhn, "The Hungarian method for the assignment problem", Naval Research Logistics
   Quarterly 2, 1955, pp. 83-97.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from entromap.explore.baselines import (ViewScores, rate_then_gradient, rebuilt, scan_gain, score_views,
                                        view_of, view_rate)
from entromap.explore.context import SelectionContext
from entromap.explore.cost import cost_factor
from entromap.explore.selection import eq33_choice, offer_runner_up
from entromap.explore.viewpoint import Viewpoint

SEPARATION = 0.5
"""Two targets' cones have their centres (half the range r along the gaze) farther apart than this
share of r: nearer, much of what they see is the same."""


def information_rate_assigned(ctx: SelectionContext) -> Viewpoint | None:
    """The robot's view in the team's assignment of distinct views [1]_ (see the module), else eq. (33)."""
    if not ctx.teammates:
        return rate_then_gradient(ctx, coordinate=True)
    return _assigned_view(rebuilt(ctx, whole_map=True)) or eq33_choice(ctx, coordinate=True)


def information_rate_assigned_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate-assigned`` without teammates: ``information-rate-uncoordinated``'s choice
    (λ = η = 1, no assignment; the teammates' bodies still obstacles on the way)."""
    return rate_then_gradient(ctx, coordinate=False)


def _assigned_view(ctx: SelectionContext) -> Viewpoint | None:
    views = score_views(ctx, scan_gain, coordinate=True)
    if views is None:
        return None
    # ρ (eq. 30) weighs the straight way from this robot alone; every robot's V_t^i stands for it
    views = views._replace(rho=np.ones(len(views.which)))
    travel = team_travel(ctx, views)
    rates = view_rate(views, travel, ctx.params.rate_distance_m)                # (robots, views)
    rates[:, views.share < views.gain.least_share] = 0.0
    targets = distinct_views(ctx, views, rates.max(axis=0))
    if len(targets) == 0:
        return None
    k = targets[own_target(rates[:, targets], team_order(ctx))]
    offer_runner_up(ctx, rates[0], k, views.which, views.gaze)
    terms = {"cost": float(cost_factor(views.travel[k], ctx.r)), "targets": float(len(targets)),
             "best_own_rate": float(rates[0].max()), "teammate_travel_m": float(travel[1:, k].min())}
    return view_of(ctx, views, int(k), float(rates[0, k]), terms)


def distinct_views(ctx: SelectionContext, views: ViewScores, worth: np.ndarray) -> np.ndarray:
    """The targets T: views that see apart, best first. The view of most ``worth`` (the best rate
    any robot of the team gets from it) is a target, and so is, in turn, each next view whose
    cone's centre (half the range r along its gaze) lies farther than ``SEPARATION``·r from every
    target's: a robot assigned to it looks at what no teammate assigned elsewhere does. Only views
    worth something count."""
    position = ctx.candidates.centres[views.which]
    centre = position + 0.5 * ctx.r * views.gaze
    left = worth > 0
    targets = []
    # ties (to 1e-9) go to the view of least x, y, then gaze: an order on the floor, not on this
    # robot's candidate list, so teammates that weigh alike pick alike
    for t in np.lexsort((views.gaze[:, 1], views.gaze[:, 0], position[:, 1], position[:, 0], -np.round(worth, 9))):
        if left[t]:
            targets.append(t)
            left &= np.linalg.norm(centre - centre[t], axis=1) > SEPARATION * ctx.r
    return np.array(targets, dtype=np.int64)


def team_travel(ctx: SelectionContext, views: ViewScores) -> np.ndarray:
    """V_t^i (robots, views), robot 0 this one: the length of the way, m, from where each robot's
    base chooses from (this robot's where it stands, each teammate's at its announced viewpoint) to
    each view's base, inf where there is none. All over this robot's traversability grid with the
    teammates' bodies left out (as :func:`~entromap.explore.partition.own_part`), so that no robot's
    costs are raised by the others' bodies: the robot that stands nearer pays less, whichever
    robot does the sums. On ``"straight"`` paths, the straight distances between the sensors."""
    if ctx.params.path == "straight":
        centres = ctx.candidates.centres[views.which]
        return np.array([np.linalg.norm(centres - x, axis=1)
                         for x in [ctx.pose.position] + [mate.pose.position for mate in ctx.teammates]])
    goals = ctx.base_goals(views.which, views.gaze)
    grid = ctx.planner.traversability(ctx.planner.obstacles)
    return np.array([ctx.planner.field_from(start, grid).distance_to(goals) for start in team_starts(ctx)])


def team_starts(ctx: SelectionContext) -> np.ndarray:
    """(robots, 2): where each robot's base chooses from, this robot's first."""
    return np.vstack([ctx.base] + [ctx.body.base_of(mate.pose.position, mate.pose.yaw) for mate in ctx.teammates])


def team_order(ctx: SelectionContext) -> np.ndarray:
    """The team's robots (0 this one, then its teammates) in an order every robot draws alike: by
    where each chooses from (this robot's base, the teammates' announced ones), x then y. Among
    assignments of equal worth the Hungarian method's choice depends on the order of the rows, and
    two robots that each put themselves first would both take the first region of a tie."""
    starts = team_starts(ctx)
    return np.lexsort((starts[:, 1], starts[:, 0]))


def own_target(worth: np.ndarray, order: np.ndarray) -> int:
    """The target robot 0 takes: the one the team's best assignment (the Hungarian method [2]_ on
    ``worth`` (robots, targets), maximised, its robots in ``order``) gives it or, when it gives it
    none worth anything (more robots than targets), its best target not given to a teammate, else
    its best target."""
    rows, cols = linear_sum_assignment(worth[order], maximize=True)
    given = dict(zip(order[rows].tolist(), cols.tolist()))
    if 0 in given and worth[0, given[0]] > 0:
        return given[0]
    free = np.ones(worth.shape[1], dtype=bool)
    free[[given[j] for j in given if j != 0]] = False
    return int(np.argmax(np.where(free, worth[0], -np.inf))) if free.any() else int(np.argmax(worth[0]))
