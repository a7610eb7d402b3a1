"""The 95 % t-interval of a mean, the one rule of the sweeps' reports and results pages."""
from __future__ import annotations

import math

import numpy as np
from scipy.special import stdtrit     # Student's t quantile: scipy.stats's t.ppf, without its second of import


def mean_ci(values) -> tuple[float | None, float | None, int]:
    """Mean and half-width of its 95% t-interval over the finite values, and their count."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if len(v) == 0:
        return None, None, 0
    if len(v) == 1:
        return float(v[0]), None, 1
    half = stdtrit(len(v) - 1, 0.975) * v.std(ddof=1) / math.sqrt(len(v))
    return float(v.mean()), float(half), len(v)
