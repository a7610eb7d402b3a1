"""Did coordination change a choice? The same strategy's choice without teammates, and which of the
terms through which teammates reach eq. (33) — λ (eq. 29), η (eq. 31), ρ (eq. 30) — made the difference.

A selection is replayed on the same map, pose and settings with no teammates at all (the
choice *alone*); where that differs from the real choice, it is replayed once per term with the
teammates seen by that term only: the term changed the choice when, alone among the three, it
already moves the choice away from the one made alone. Replays are pure functions of the map and
the announcements (no random draws), so comparing never changes a mission.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Collection

import numpy as np

from entromap.explore.context import TEAM_TERMS
from entromap.explore.viewpoint import Viewpoint

Choose = Callable[[Collection[str] | None], "Viewpoint | None"]
"""``choose(team_terms)``: the selection replayed with the teammates seen only by ``team_terms``
(None: without teammates)."""


@dataclass(frozen=True)
class Counterfactual:
    """The choice made alone, whether the real one differs from it, and the terms that changed it
    (those of :data:`~entromap.explore.context.TEAM_TERMS` that do; empty when none alone does, as
    when only their product moves the choice; None when not asked)."""

    alone: Viewpoint | None
    changed: bool
    changed_by: tuple[str, ...] | None = None


def same_choice(a: Viewpoint | None, b: Viewpoint | None, voxel_size: float, gaze_directions: int) -> bool:
    """Whether two choices are one: both none, or sensors within half a voxel gazing within half the
    angle between two of the ring's gaze directions (what separates two candidates of a selection)."""
    if a is None or b is None:
        return a is None and b is None
    near = float(np.linalg.norm(np.asarray(a.position) - np.asarray(b.position))) <= 0.5 * voxel_size
    return near and abs(math.remainder(a.yaw - b.yaw, 2 * math.pi)) <= math.pi / gaze_directions


def compare_alone(chosen: Viewpoint | None, choose: Choose, voxel_size: float, gaze_directions: int,
                  attribute: bool = False) -> Counterfactual:
    """``chosen`` against the choice made alone (``choose(None)``) and, with ``attribute``, which terms
    changed it (``choose((term,))`` for each term, only when the choice changed)."""
    def same(a, b):
        return same_choice(a, b, voxel_size, gaze_directions)

    alone = choose(None)
    changed = not same(chosen, alone)
    by = None
    if attribute:
        by = tuple(t for t in TEAM_TERMS if not same(choose((t,)), alone)) if changed else ()
    return Counterfactual(alone, changed, by)
