"""The grid of a sweep, and the default one's team sizes and seeds, in a module that imports nothing
(the command line's help shows them); :func:`labsim.experiments.sweep.default_grid` picks the strategies."""
from __future__ import annotations

from dataclasses import dataclass

TEAMS = (1, 2)
SEEDS = 3
"""The default grid's team sizes and seeds: minutes on two cores."""
FULL_TEAMS = (1, 2, 4)
FULL_SEEDS = 10
"""The full grid's: hours."""


@dataclass(frozen=True)
class Grid:
    """The (strategy, team size, seed) combinations a sweep runs."""

    strategies: tuple[str, ...]
    robots: tuple[int, ...]
    seeds: int

    @property
    def runs(self) -> int:
        return len(self.strategies) * len(self.robots) * self.seeds
