"""Beyond the paper: the team splits the floor by a geodesic Voronoi partition (strategy ``"partitioned"``).

Each robot explores the part of Γ's floor that lies nearer to it, along the
floor, than to any teammate's announced viewpoint: eq. (33) without λ and η
(as the paper's ``uncoordinated``) over the candidates of N_Γ(x, r) in that
part, or over all of N_Γ(x, r) when the part holds nothing worth the way; its
views of the frontier anywhere leave the frontier in teammates' announced
visible regions W_i to them, as the paper's ``coordinated`` does. The team is
coordinated by where each robot looks next, not by how much of a view is
shared: two robots never head for neighbouring viewpoints, and each travels
less, for the nearest robot takes the work around it. Distances are path
lengths over the robot's own traversability grid (teammates' bodies left
out, so a teammate's own spot is a start), so a wall between two robots
splits the rooms, not the straight line between them.

References
----------
.. [1] K. M. Wurm, C. Stachniss and W. Burgard, "Coordinated multi-robot
   exploration using a segmentation of the environment", Proc. IEEE/RSJ IROS,
   2008, pp. 1160-1165.
.. [2] J. Hu, H. Niu, J. Carrasco, B. Lennox and F. Arvin, "Voronoi-based
   multi-robot autonomous exploration in unknown environments via deep
   reinforcement learning", IEEE Trans. Veh. Technol. 69(12), 2020.
"""
from __future__ import annotations

import numpy as np

from entromap.explore.context import SelectionContext
from entromap.explore.selection import eq33_choice
from entromap.explore.viewpoint import Viewpoint


def own_part(ctx: SelectionContext) -> np.ndarray:
    """Which candidates (bool, one per candidate) put the robot's base no farther along the floor from
    the robot than from every teammate's announced viewpoint's base; ties are the robot's, and a spot
    no teammate's path reaches is its own."""
    goals = ctx.base_goals(np.arange(len(ctx.candidates.index)))
    grid = ctx.planner.traversability(ctx.planner.obstacles)
    mine = ctx.planner.field_from(ctx.base, grid).distance_to(goals)
    own = np.ones(len(goals), dtype=bool)
    for mate in ctx.teammates:
        theirs = ctx.planner.field_from(ctx.body.base_of(mate.pose.position, mate.pose.yaw), grid).distance_to(goals)
        own &= mine <= theirs
    return own


def partitioned(ctx: SelectionContext) -> Viewpoint | None:
    """Eq. (33) without λ and η over the robot's part of the floor (:func:`own_part`), else over
    all of N_Γ(x, r)."""
    if not ctx.teammates:
        return eq33_choice(ctx, coordinate=False)
    vp = eq33_choice(ctx, coordinate=False, within=own_part(ctx))
    return vp if vp is not None else eq33_choice(ctx, coordinate=False)


def partitioned_uncoordinated(ctx: SelectionContext) -> Viewpoint | None:
    """``partitioned``'s twin: without the teammates' viewpoints the robot's part is the whole floor,
    which is ``uncoordinated``."""
    return eq33_choice(ctx, coordinate=False)
