"""The teammates over a selection's region: their views W_i (eq. 18), their bodies O_F\\i and the
weights through which they enter λ (eq. 29)."""
from __future__ import annotations

from functools import cached_property

import numpy as np

from entromap.explore.cones import GazeRing, cone_mask, cone_table
from entromap.explore.frozen import Frozen
from entromap.explore.mutual_information import team_visible_voxels
from entromap.explore.profile import timed
from entromap.explore.region import Region
from entromap.explore.team import Teammate, body_box
from entromap.explore.visibility import visible_voxels
from entromap.validate import check_instance

MAX_TEAMMATES = 62   # one bit each in an int64 flag word
TEAM_TERMS = ("lambda", "eta", "rho")
"""The terms of eq. (33) through which teammates reach a selection: λ (eq. 29, their views W_i), η (eq. 31,
their bodies in view) and ρ (eq. 30, their bodies in the way, and the planner's detours round them)."""


def flag_dtype(teammates: int) -> np.dtype:
    """The narrowest integer with a bit for each of ``teammates`` (at most :data:`MAX_TEAMMATES`): the
    body flags span a selection's region, 8 bytes a voxel as int64, where a team of 8 needs one."""
    for dtype in (np.uint8, np.uint16, np.uint32):
        if teammates <= np.iinfo(dtype).bits:
            return np.dtype(dtype)
    return np.dtype(np.int64)


def check_team(teammates, team_terms) -> tuple[list[Teammate], frozenset]:
    """``teammates`` as a list of at most :data:`MAX_TEAMMATES` Teammate, and ``team_terms`` as a set
    of :data:`TEAM_TERMS`."""
    if isinstance(teammates, Teammate):
        raise TypeError("teammates must be a sequence of Teammate, got a single Teammate")
    teammates = [] if teammates is None else list(teammates)
    for j, t in enumerate(teammates):
        check_instance(f"teammates[{j}]", t, Teammate)
    if len(teammates) > MAX_TEAMMATES:
        raise ValueError(f"at most {MAX_TEAMMATES} teammates are supported, got {len(teammates)}")
    team_terms = frozenset(team_terms)
    if not team_terms <= set(TEAM_TERMS):
        raise ValueError(f"team_terms must be among {TEAM_TERMS}, got {sorted(team_terms)}")
    return teammates, team_terms


class TeamRegion(Frozen):
    """``teammates`` over ``region``, seen only by the terms of ``team_terms`` (:data:`TEAM_TERMS`); with
    the camera's half ``fields`` (rad), their views are its frustum (:func:`~entromap.explore.cones.cone_table`)."""

    def __init__(self, region: Region, teammates, team_terms=TEAM_TERMS, fields=None):
        teammates, team_terms = check_team(teammates, team_terms)
        self._set(region=region, teammates=teammates, team_terms=team_terms, fields=fields, profiler=region.profiler)

    @cached_property
    @timed
    def team_visible(self) -> np.ndarray:
        """W_i, eq. (18): voxels of the region the teammates see from their selected poses."""
        masks = (self.teammate_view(t) for t in self.teammates if self.in_reach(t)) \
            if "lambda" in self.team_terms else ()
        return team_visible_voxels(masks, self.region.shape)

    def in_reach(self, mate: Teammate) -> bool:
        """Whether the teammate's view (range r) can reach the region's box: a far teammate's cannot."""
        g = self.region
        x = mate.pose.position
        gap = np.maximum(np.maximum(g.lo * g.voxel_size - x, x - g.hi * g.voxel_size), 0.0)
        return float(np.linalg.norm(gap)) <= mate.r + g.voxel_size

    @cached_property
    def team_weights(self) -> np.ndarray:
        """H(C_l)·[l ∈ W_i]: summed over Z_i(Y_l) it is I(C_i(Y_l); T_i), eq. (9)."""
        return np.where(self.team_visible, self.region.entropy, 0.0)[None]

    @cached_property
    def team_drop_weights(self) -> np.ndarray:
        """ΔH(C_l)·[l ∈ W_i], with ΔH the entropy one more scan is expected to remove from voxel l
        (:attr:`Region.scan_information`): summed over Z_i(Y_l), what the teammates' scans take from
        this view's information (for the ``coordinated-drop`` strategy)."""
        return np.where(self.team_visible, self.region.scan_information, 0.0)[None]

    @cached_property
    @timed
    def team_bodies(self) -> np.ndarray:
        """O_F\\i: flags over the region (:func:`flag_dtype`), bit j where teammate j's body is."""
        g = self.region
        dtype = flag_dtype(len(self.teammates))
        bits = np.zeros(g.shape, dtype=dtype)
        for j, t in enumerate(self.teammates):
            # over the box of its body only: a whole region's mask per teammate would cost the region
            lo, hi = body_box(g.grid, t.pose.position, t.body_radius, g.lo, g.hi)
            if np.all(hi > lo):
                box = tuple(slice(a, b) for a, b in zip(lo - g.lo, hi - g.lo))
                bits[box] |= t.body_voxels(g.grid, lo, hi, g.floor).astype(dtype) << dtype.type(j)
        return bits

    def teammate_view(self, mate: Teammate) -> np.ndarray:
        """The voxels of the region ``mate`` sees from its announced pose (dense bool): its cone, or the
        camera's frustum with ``fields``, occluded by the region's covered voxels when occlusion-aware."""
        g = self.region
        heading = mate.pose.heading()
        if g.blocked is None and self.fields is None:
            return visible_voxels(g.grid, g.lo, g.hi, mate.pose.position, heading, mate.r, mate.alpha)
        table = cone_table(GazeRing(heading, np.zeros(3), np.zeros(3), 1), mate.r / g.voxel_size,
                           mate.alpha, with_ancestors=g.blocked is not None, fields=self.fields)
        origin = g.grid.index(mate.pose.position[None])[0] - g.lo
        return cone_mask(table, origin, 0, g.shape, g.blocked)
