"""Paired statistics of a coordinated method against its uncoordinated twin, seed by seed.

A seed gives both methods the same start poses and noise, so each seed yields one ratio
t_coordinated / t_twin. The ratios are summarised on the log scale, where a ratio and its inverse
are symmetric: the geometric mean of the per-seed ratios with the back-transformed 95 % t-interval
of the mean log ratio, and the equivalence test (TOST) on the same log ratios.

References
----------
Schuirmann, D. J. (1987). A comparison of the two one-sided tests procedure and the power approach
for assessing the equivalence of average bioavailability. J. Pharmacokinet. Biopharm. 15, 657-680.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import stdtr, stdtrit   # Student's t cdf and its inverse: scipy.stats's t, without its import

from labsim.experiments.intervals import mean_ci

EQUIVALENT, NOT_SHOWN, DIFFERENT = "equivalent within ±{m:g} %", "not shown equivalent", "different"
TIE = 1e-9
"""Per-seed ratios within this of 1 are ties (the two methods took the same time)."""


@dataclass(frozen=True)
class PairedRatio:
    """t_coordinated / t_twin over the seeds where both were measured."""

    n: int
    ratio: float | None
    """Geometric mean of the per-seed ratios."""
    lo: float | None
    hi: float | None
    """95 % t-interval of the geometric mean (None below two seeds)."""
    wins: int
    """Seeds where the coordinated method was faster."""
    losses: int
    ties: int
    tost_p: float | None
    """The larger p of the two one-sided tests; equivalence shown when below alpha."""
    verdict: str

    @property
    def sooner_percent(self) -> float | None:
        """How much sooner the coordinated method got there, % (negative: later)."""
        return None if self.ratio is None else 100.0 * (1.0 - self.ratio)


def paired(coordinated, twin) -> tuple[np.ndarray, np.ndarray]:
    """The seeds where both values are finite numbers, as two aligned arrays."""
    keep = [(a, b) for a, b in zip(coordinated, twin, strict=True) if _finite(a) and _finite(b)]
    a = np.array([k[0] for k in keep], dtype=float)
    b = np.array([k[1] for k in keep], dtype=float)
    return a, b


def tost(log_ratios, margin: float = 0.05, alpha: float = 0.05) -> tuple[float | None, str]:
    """Two one-sided t-tests of the mean log ratio against ln(1 - margin) and ln(1 + margin).

    Returns the TOST p (the larger one-sided p) and the verdict: equivalent when that p < alpha;
    otherwise "different" when the two-sided t-test of a mean log ratio of 0 gives p < alpha, else
    "not shown equivalent". Below two seeds: None and "not shown equivalent".
    """
    x = np.asarray(log_ratios, dtype=float)
    if not 0 < margin < 1:
        raise ValueError(f"margin must be in (0, 1), got {margin}")
    if len(x) < 2:
        return None, NOT_SHOWN
    low, high = math.log(1 - margin), math.log(1 + margin)
    mean, se, df = x.mean(), x.std(ddof=1) / math.sqrt(len(x)), len(x) - 1
    if se == 0:                       # every seed the same ratio: the test is the comparison itself
        inside = low < mean < high
        return (0.0, EQUIVALENT.format(m=100 * margin)) if inside else (1.0, DIFFERENT)
    p_low = stdtr(df, -(mean - low) / se)             # H0: mean <= low
    p_high = stdtr(df, (mean - high) / se)            # H0: mean >= high
    p = float(max(p_low, p_high))
    if p < alpha:
        return p, EQUIVALENT.format(m=100 * margin)
    p_diff = 2 * stdtr(df, -abs(mean) / se)
    return p, DIFFERENT if p_diff < alpha else NOT_SHOWN


def paired_ratio(coordinated, twin, margin: float = 0.05, alpha: float = 0.05) -> PairedRatio:
    """Per-seed times of the two methods (None where a run did not get there) to a :class:`PairedRatio`."""
    a, b = paired(coordinated, twin)
    if len(a) == 0:
        return PairedRatio(0, None, None, None, 0, 0, 0, None, NOT_SHOWN)
    if (a <= 0).any() or (b <= 0).any():
        raise ValueError("paired times must be positive")
    ratios = a / b
    logs = np.log(ratios)
    ties = int((abs(ratios - 1) <= TIE).sum())
    wins = int((ratios < 1 - TIE).sum())
    lo = hi = None
    if len(logs) > 1:
        half = stdtrit(len(logs) - 1, 1 - alpha / 2) * logs.std(ddof=1) / math.sqrt(len(logs))
        lo, hi = float(math.exp(logs.mean() - half)), float(math.exp(logs.mean() + half))
    p, verdict = tost(logs, margin, alpha)
    return PairedRatio(len(logs), float(math.exp(logs.mean())), lo, hi, wins, len(logs) - wins - ties, ties,
                       p, verdict)


def share_of_single(team, single) -> tuple[float | None, float | None, int]:
    """The team's time as % of one robot's, per seed: mean, 95 % t half-width (None below two), count."""
    a, b = paired(team, single)
    return mean_ci(100.0 * a / b)


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
