"""Beyond the paper: λ over the teammates' announced ways and next views (strategy
``"information-rate-paths"``).

λ (eq. 29) weighs the mutual information (eq. 9) of a view with W_i, the teammates' announced views
(eq. 18): one view each, a few per cent of the floor, gone once the teammate acquires it. A
teammate announces where it goes, and so where it will be looking for as long as it drives there:
its sensor faces along its way, and its next views begin where the way ends. Team exploration in
the field discounts a target by all that a teammate is expected to sense along its planned path,
not only at its goal [1]_, [2]_. Here the teammates' visible map grows to

W_i⁺ = W_i ∪ ⋃_j ⋃_{p ∈ u_j} Z_j(p, â_j(p)),

the visible regions (eq. 15, occlusion-aware as the baselines' views, of teammate j's range r_j
and half-angle α_j) of its sensor at poses p sampled along its way u_j (:func:`route_poses`: the
path this robot's planner finds on its own map from where j stood as it announced to its announced
viewpoint, every ``ROUTE_SPACING``·r_j, gazing along the way). ``information-rate``'s λ_g weighs
the information a view shares with W_i⁺ (:func:`route_gain`): a robot leaves to a teammate the
space it is driving into, for the whole of its drive. Alone, W_i⁺ is empty and the robot chooses
as ``information-rate``. ``"information-rate-paths-uncoordinated"`` is its twin without teammates:
``information-rate-uncoordinated``'s choice.

References
----------
.. [1] R. Simmons, D. Apfelbaum, W. Burgard, D. Fox, M. Moors, S. Thrun and H. Younes,
   "Coordination for multi-robot exploration and mapping", Proc. AAAI 2000, pp. 852-858
   (a target's utility discounted by what the teammates' planned targets will sense).
.. [2] J. Faigl, M. Kulich and L. Přeučil, "Goal assignment using distance cost in multi-robot
   exploration", Proc. IEEE/RSJ IROS 2012, pp. 3741-3746 (teammates' planned paths as the
   cost and coverage of their goals).
"""
from __future__ import annotations

import numpy as np

from entromap.explore.baselines import ViewGain, rate_then_gradient, scan_gain
from entromap.explore.cones import GazeRing, cone_mask, cone_table
from entromap.explore.context import SelectionContext
from entromap.explore.team import Teammate
from entromap.explore.viewpoint import Viewpoint
from entromap.pose import heading

ROUTE_SPACING = 0.5
"""Poses along a teammate's way lie this share of its range r_j apart: its cones, of length r_j,
overlap by half, so the way's visible map has no gaps."""


def information_rate_paths(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate`` with λ over the teammates' ways and announced views W_i⁺ (see the module)."""
    return rate_then_gradient(ctx, coordinate=True, view_gain=route_gain)


def information_rate_paths_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``information-rate-paths`` without teammates (λ = η = 1, W_i⁺ ignored):
    ``information-rate-uncoordinated``'s choice, the teammates' bodies still obstacles on the way."""
    return rate_then_gradient(ctx, coordinate=False)


def route_gain(ctx: SelectionContext) -> ViewGain:
    """``information-rate``'s gain (:func:`scan_gain`) with λ's team map W_i⁺ (:func:`route_visible`)."""
    return scan_gain(ctx, team=route_visible(ctx))


def route_visible(ctx: SelectionContext) -> np.ndarray:
    """W_i⁺ over the context's region: W_i (eq. 18) and the visible regions of every teammate's
    sensor at :func:`route_poses` along its way."""
    seen = ctx.team_visible.copy()
    if not ctx.teammates:
        return seen
    grid = ctx.planner.traversability(ctx.planner.obstacles)
    for mate in ctx.teammates:
        for position, gaze in route_poses(ctx, mate, grid):
            seen |= sight(ctx, position, gaze, mate.r, mate.alpha)
    return seen


def route_poses(ctx: SelectionContext, mate: Teammate, grid) -> list[tuple[np.ndarray, np.ndarray]]:
    """Sensor poses (position (3,), unit gaze (3,)) every ``ROUTE_SPACING``·r_j along teammate j's way,
    its announced viewpoint's own pose left out (W_i holds its view): its base's path on ``grid``
    (this robot's traversability grid) from where it stood as it announced to where its viewpoint
    puts it, straight where this robot's map holds none; the sensor ahead of the base along the way,
    at the announced height and pitch."""
    goal = ctx.body.base_of(mate.pose.position, mate.pose.yaw)
    path = ctx.planner.field_from(mate.position, grid).path_to(goal)
    way = np.stack([mate.position, goal]) if path is None else path.waypoints
    poses = []
    for a, b in zip(way[:-1], way[1:]):
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            continue
        yaw = float(np.arctan2(b[1] - a[1], b[0] - a[0]))
        gaze = heading(yaw, mate.pose.pitch)
        for s in np.arange(0.0, length, ROUTE_SPACING * mate.r):
            base = a + (b - a) * (s / length)
            position = np.append(base + ctx.body.sensor_forward_m * gaze[:2], mate.pose.position[2])
            poses.append((position, gaze))
    return poses


def sight(ctx: SelectionContext, position, gaze, r: float, alpha: float) -> np.ndarray:
    """The visible region (eq. 15) of a sensor at ``position`` gazing along ``gaze``, of range ``r`` and
    half-angle ``alpha``, over the context's region: a dense bool mask, ending at what hides the
    rest when the context is occlusion-aware (:attr:`SelectionContext.blocked`)."""
    table = cone_table(GazeRing(np.asarray(gaze, dtype=np.float64), np.zeros(3), np.zeros(3), 1),
                       r / ctx.voxel_size, alpha, with_ancestors=True, fields=ctx.fields)
    origin = ctx.grid.index(np.reshape(position, (1, 3)))[0] - ctx.lo
    return cone_mask(table, origin, 0, ctx.shape, ctx.blocked)
