"""The 95 % t-interval of a mean that the sweeps' reports and the results pages quote."""
import math

import numpy as np

from labsim.experiments.intervals import mean_ci


def test_the_half_width_is_scipy_stats_t_interval_to_the_bit():
    from scipy import stats          # the reference; imported here, not in every worker's collection

    rng = np.random.default_rng(3)
    for n in (2, 3, 10, 40):
        v = rng.normal(5.0, 2.0, n)
        want = stats.t.ppf(0.975, n - 1) * v.std(ddof=1) / math.sqrt(n)
        assert mean_ci(v.tolist()) == (float(v.mean()), float(want), n)


def test_missing_and_infinite_values_are_left_out():
    assert mean_ci([None, math.inf, 2.0, math.nan, 4.0])[::2] == (3.0, 2)
    assert mean_ci([None, 7.0]) == (7.0, None, 1)
    assert mean_ci([]) == (None, None, 0)
