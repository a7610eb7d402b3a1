"""Why a robot chose what it chose: one selection's terms, its runner-up and, when empty, its reason.

A :class:`SelectionTrace` given to :func:`~entromap.explore.selection.select_viewpoint`
(``trace=``) is filled with the outcome of that selection: the chosen
viewpoint with the very terms the strategy computed its utility from
(eq. 33: ‖∇H_Γ‖_N, λ, ρ, η, ϑ), where the choice came from (the strategy's
own search or the view of the frontier anywhere), the best option it beat,
and why nothing was chosen when nothing was; and, filled by the robot
(:meth:`SelectionTrace.compare`), the choice the same strategy makes without
teammates and which of λ, η, ρ changed it (:mod:`entromap.explore.counterfactual`).
:meth:`SelectionTrace.row` is one row of a mission's ``selections.csv``
(:data:`SELECTION_COLUMNS`).
Without a trace the strategies skip the runner-up bookkeeping entirely.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from entromap.explore.viewpoint import Viewpoint

TERMS = ("gradient", "lambda", "rho", "eta", "cost")
"""The factors of eq. (33)'s argument, each its own column."""
WALL_CLOCK_TERMS = ("planning_ms",)
"""Terms measured on the machine's clock, left out so a rerun writes the same rows."""
SELECTION_COLUMNS = ("time_s", "robot", "strategy", "source",
                     "candidate_x", "candidate_y", "candidate_z", "candidate_yaw",
                     *TERMS, "utility",
                     "runner_up_source", "runner_up_x", "runner_up_y", "runner_up_z", "runner_up_yaw",
                     "runner_up_utility", "other_terms", "reason",
                     "alone_x", "alone_y", "alone_z", "alone_yaw", "coordination_changed", "changed_by")
"""Columns of ``selections.csv``: positions in m (the sensor's, on arrival), yaws in rad. The ``alone_``
columns are the choice without teammates, ``coordination_changed`` whether the choice differs from it
and ``changed_by`` the terms (``lambda``, ``eta``, ``rho``, ``;``-separated) that changed it; all empty
where the robot knew no teammate (the two choices are then one) or chose nothing."""

EQ33, BASELINE, FRONTIER = "eq33", "baseline", "frontier"
"""Sources of an option: eq. (33) over N_Γ(x, r) (the paper's strategies), another strategy's own
search, or :func:`~entromap.explore.frontier.view_frontier`."""
NOTHING = "nothing to do: no candidate of positive utility and no reachable view of the frontier"
NO_PATH = "no path to the chosen viewpoint"
REFUSED = "refused: it puts the base nearer a sonar echo than the platform was just stopped"


@dataclass(frozen=True)
class Option:
    """A viewpoint a selection weighed: where the sensor would stand, its gaze's yaw and its utility."""

    source: str
    position: tuple[float, float, float]
    yaw: float
    utility: float


class SelectionTrace:
    """The record of one selection (see the module docstring); reusable, each selection resets it."""

    def __init__(self):
        self.reset("", "")

    def reset(self, strategy: str, own: str) -> None:
        """Forget the last selection: ``strategy``, whose own search is source ``own``, is about to select."""
        self.strategy, self._own = strategy, own
        self.source = ""
        self.chosen: Viewpoint | None = None
        self.runner_up: Option | None = None
        self.reason = ""
        self._offered: list[Option] = []
        self.coordination = None

    def offer(self, position, gaze, utility: float) -> None:
        """The strategy's best option but the one it returns (its runner-up): sensor ``position`` (3,)
        gazing along ``gaze`` (3,), of ``utility``."""
        self._offered.append(Option(self._own, tuple(float(v) for v in position),
                                    float(np.arctan2(gaze[1], gaze[0])), float(utility)))

    def settle(self, chosen: Viewpoint | None, source: str, beaten: tuple = ()) -> None:
        """The outcome: ``chosen`` (None when nothing was) from ``source``, having beaten the
        (source, Viewpoint) pairs ``beaten`` besides what was offered; the runner-up is the best of those."""
        options = self._offered + [Option(s, tuple(map(float, v.position)), float(v.yaw), float(v.utility))
                                   for s, v in beaten if v is not None]
        self.chosen, self.source = chosen, source if chosen is not None else ""
        self.runner_up = max(options, key=lambda o: o.utility, default=None) if chosen is not None else None
        if chosen is None:
            self.reason = NOTHING
        elif chosen.path is None:
            self.reason = NO_PATH

    def refuse(self) -> None:
        """The robot would not take the choice (:data:`REFUSED`); it stays in the row, for the record."""
        self.reason = REFUSED

    def compare(self, coordination) -> None:
        """The choice against the one made without teammates (a
        :class:`~entromap.explore.counterfactual.Counterfactual`)."""
        self.coordination = coordination

    def row(self, time_s: float, robot: int) -> list:
        """The selection as a row of :data:`SELECTION_COLUMNS` (None where a column does not apply)."""
        vp, up = self.chosen, self.runner_up
        terms = {} if vp is None else vp.terms
        other = ";".join(f"{k}={terms[k]!r}" for k in sorted(terms) if k not in TERMS + WALL_CLOCK_TERMS)
        return [float(time_s), int(robot), self.strategy, self.source,
                *([None] * 4 if vp is None else [*map(float, vp.position), float(vp.yaw)]),
                *[_number(terms.get(k)) for k in TERMS], None if vp is None else float(vp.utility),
                *([None] * 6 if up is None else [up.source, *up.position, up.yaw, up.utility]),
                other, self.reason, *self._compared()]

    def _compared(self) -> list:
        c = self.coordination
        if c is None:
            return [None] * 6
        alone = [None] * 4 if c.alone is None else [*map(float, c.alone.position), float(c.alone.yaw)]
        return [*alone, bool(c.changed), None if c.changed_by is None else ";".join(c.changed_by)]


def _number(value):
    return None if value is None else float(value)
